//! The threads of Mesa's software rasterizers (llvmpipe for GL, lavapipe for Vulkan): by
//! default one per core, which the rasterizer wakes for every frame and waits for at its end.
//! For a small render window (at most [`SINGLE_THREAD_MAX_PX`] pixels: the window around the
//! ROI that the tracker reads) those hand-offs cost more than they save, most of all when the
//! other cores run the physics or when an idle virtual CPU is slow to wake, so the rasterizer
//! is asked to draw on the calling thread (`LP_NUM_THREADS=0`). Mesa reads the variable once,
//! when it opens its screen, so the first camera of the process decides; a value the user set
//! is kept. A GPU driver ignores the variable.

use crate::frame::PixelRect;

/// The largest render window drawn on the calling thread [px]: four of llvmpipe's 64 x 64
/// tiles.
pub const SINGLE_THREAD_MAX_PX: u64 = 4 * 64 * 64;

/// Ask for rasterization on the calling thread when the first camera draws `window` (module
/// doc). Called before the process's first graphics instance is created.
pub(super) fn choose(window: PixelRect) {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if on_calling_thread(window, std::env::var_os("LP_NUM_THREADS").is_some()) {
            std::env::set_var("LP_NUM_THREADS", "0");
        }
    });
}

/// Whether a first window `window` is drawn on the calling thread when the user has (`set`)
/// or has not set `LP_NUM_THREADS` (module doc).
fn on_calling_thread(window: PixelRect, set: bool) -> bool {
    !set && window.width as u64 * window.height as u64 <= SINGLE_THREAD_MAX_PX
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(width: u32, height: u32) -> PixelRect {
        PixelRect {
            x: 3,
            y: 5,
            width,
            height,
        }
    }

    #[test]
    fn a_small_window_is_drawn_on_the_calling_thread_unless_the_user_chose() {
        // the window around the default 128 x 32 px ROI
        assert!(on_calling_thread(rect(138, 42), false));
        assert!(on_calling_thread(rect(128, 128), false));
        assert!(!on_calling_thread(rect(138, 42), true));
        // a whole 320 x 240 sensor keeps Mesa's threads
        assert!(!on_calling_thread(rect(320, 240), false));
        assert!(!on_calling_thread(rect(129, 128), false));
    }
}
