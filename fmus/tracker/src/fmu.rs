//! The `tracker` FMU's model: frames in, the node's motion and the next readout window out
//! (docs/MODEL.md "Tracker"; the crate doc states the rules).

use marths_camera::gray_frame::{decode, is_no_frame};
use marths_camera::NodeTracker;
use marths_camera::NodeTrackerMemory;
use marths_fmi::{Context, Error, FmuSpec, Model, Result, Values};
use serde::{Deserialize, Serialize};

use crate::settings::Settings;
use crate::variables::vr;

/// What the tracker has seen: the saved part of its FMU state beside its settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Seen {
    /// The reference frame's bytes (a restored tracker takes it again).
    reference: Option<Vec<u8>>,
    /// Index of the last frame tracked.
    last: Option<u32>,
    /// The node's displacement [m] and rotation [rad] at that frame.
    reading: (f64, f64),
}

/// The tracker FMU's model as built at initialization.
pub struct Tracker {
    settings: Settings,
    node: NodeTracker,
    seen: Seen,
}

/// What `save_state` stores.
type State = (Settings, Seen, NodeTrackerMemory);

impl Tracker {
    /// Read the parameters, build the tracker and take the frame of `image` if the host gave
    /// one (it must then be the reference, frame 0); write the outputs.
    pub fn new(vars: &mut Values) -> Result<Tracker> {
        let settings = Settings::read(vars).map_err(Error::new)?;
        let node = settings.node_tracker().map_err(Error::new)?;
        let mut t = Tracker {
            settings,
            node,
            seen: Seen::default(),
        };
        t.take(vars)?;
        Ok(t)
    }

    /// Track the frame of `image` unless it was tracked already (crate doc), write the outputs.
    pub fn take(&mut self, vars: &mut Values) -> Result<()> {
        let bytes = vars.binary(vr::IMAGE);
        if !is_no_frame(bytes) {
            let (index, frame) =
                decode(bytes).map_err(|e| Error::new(format!("input image: {e}")))?;
            if self.seen.last != Some(index) {
                let sensor = [frame.full_width, frame.full_height];
                if sensor != self.settings.optics.layout.sensor {
                    return Err(Error::new(format!(
                        "input image: frame {index} comes from a {} x {} px sensor, but \
                         camera_width x camera_height = {} x {} px: set them (and the lens) to \
                         the camera's",
                        sensor[0],
                        sensor[1],
                        self.settings.optics.layout.sensor[0],
                        self.settings.optics.layout.sensor[1]
                    )));
                }
                match self.seen.last {
                    None if index != 0 => {
                        return Err(Error::new(format!(
                            "input image: frame {index} came before the reference frame 0 (the \
                             tracker was started after the camera): start both together, or \
                             restore the tracker's state with the camera's"
                        )))
                    }
                    Some(last) if index < last => {
                        return Err(Error::new(format!(
                            "input image: frame {index} after frame {last} (the camera was \
                             restarted): reset the tracker with the camera"
                        )))
                    }
                    _ => {}
                }
                let reading = self
                    .node
                    .track(&frame)
                    .map_err(|e| Error::new(format!("tracker, frame {index}: {e}")))?;
                if index == 0 {
                    self.seen.reference = Some(bytes.to_vec());
                }
                self.seen.last = Some(index);
                self.seen.reading = reading;
            }
        }
        self.write_outputs(vars);
        Ok(())
    }

    fn write_outputs(&self, vars: &mut Values) {
        vars.set_real(vr::X_CAMERA, self.seen.reading.0);
        vars.set_real(vr::THETA_CAMERA, self.seen.reading.1);
        vars.set_integer(
            vr::FRAME,
            self.seen.last.map_or(0, |i| i.min(i32::MAX as u32) as i32),
        );
        let w = self.node.next_window();
        vars.set_integer(vr::AOI_X, w.x as i32);
        vars.set_integer(vr::AOI_Y, w.y as i32);
        vars.set_integer(vr::AOI_WIDTH, w.width as i32);
        vars.set_integer(vr::AOI_HEIGHT, w.height as i32);
    }

    /// The tracker of bytes from [`Model::save_state`]: built from the saved settings, the
    /// saved reference frame taken again, then the saved memory.
    pub fn restore(bytes: &[u8]) -> Result<Tracker> {
        let (settings, seen, memory): State = marths_fmi::state::decode(bytes)?;
        let mut node = settings.node_tracker().map_err(Error::new)?;
        if let Some(reference) = &seen.reference {
            let (_, frame) = decode(reference)
                .map_err(|e| Error::new(format!("FMU state bytes are corrupt: {e}")))?;
            node.track(&frame).map_err(Error::new)?;
        }
        node.set_memory(&memory).map_err(|e| {
            Error::new(format!(
                "FMU state bytes are corrupt: the tracker's memory does not fit: {e}"
            ))
        })?;
        Ok(Tracker {
            settings,
            node,
            seen,
        })
    }
}

impl Model for Tracker {
    fn spec() -> FmuSpec {
        FmuSpec::new(
            "tracker",
            "v-maRTHS camera tracker: the node's displacement and rotation from the camera frames \
             the plant outputs with tracker = external (an FMI 3.0 Binary image), and the \
             readout window of the next frame",
            vr::variables(),
        )
    }

    fn build(vars: &mut Values, _ctx: &Context) -> Result<Self> {
        Tracker::new(vars)
    }

    fn do_step(&mut self, vars: &mut Values, _time: f64, _step: f64, _ctx: &Context) -> Result<()> {
        self.take(vars)
    }

    fn save_state(&self) -> Result<Vec<u8>> {
        marths_fmi::state::encode(&(&self.settings, &self.seen, self.node.memory()))
    }

    fn load_state(bytes: &[u8], _previous: Option<Self>, _ctx: &Context) -> Result<Self> {
        Tracker::restore(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_camera::gray_frame::encode_into;
    use marths_camera::lucas_kanade::test_pattern::pattern_frame;
    use marths_camera::{RigidMotion, RoiLayout};

    /// A whole-sensor frame of the trackers' test pattern moved right by `shift` px.
    fn image(index: u32, shift: f64, sensor: [u32; 2]) -> Vec<u8> {
        let [w, h] = sensor;
        let m = RigidMotion {
            tx: shift,
            ty: 0.0,
            phi: 0.0,
        };
        let c = [(w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0];
        let mut b = Vec::new();
        encode_into(&pattern_frame(w, h, m, c[0], c[1]), index, &mut b).unwrap();
        b
    }

    fn fresh() -> (Tracker, Values) {
        let mut v = Values::from_spec(&Tracker::spec());
        let t = Tracker::new(&mut v).unwrap();
        (t, v)
    }

    #[test]
    fn the_first_window_is_the_roi_with_its_margin_before_any_frame() {
        let (_, v) = fresh();
        let w = RoiLayout {
            sensor: [320, 240],
            roi_px: [128, 32],
        }
        .window(&RigidMotion::default());
        let aoi = [vr::AOI_X, vr::AOI_Y, vr::AOI_WIDTH, vr::AOI_HEIGHT].map(|h| v.integer(h));
        assert_eq!(aoi, [w.x, w.y, w.width, w.height].map(|x| x as i32));
        assert_eq!((v.real(vr::X_CAMERA), v.integer(vr::FRAME)), (0.0, 0));
    }

    #[test]
    fn frames_track_once_each_and_bad_ones_are_errors_naming_the_cause() {
        let (mut t, mut v) = fresh();
        v.set_binary(vr::IMAGE, &image(3, 0.0, [320, 240]));
        let e = t.take(&mut v).unwrap_err().message;
        assert!(e.contains("before the reference frame 0"), "{e}");
        v.set_binary(vr::IMAGE, &image(0, 0.0, [160, 120]));
        let e = t.take(&mut v).unwrap_err().message;
        assert!(e.contains("camera_width x camera_height"), "{e}");
        v.set_binary(vr::IMAGE, b"MGF2 and more bytes than a header");
        let e = t.take(&mut v).unwrap_err().message;
        assert!(e.contains("input image") && e.contains("magic"), "{e}");

        v.set_binary(vr::IMAGE, &image(0, 0.0, [320, 240]));
        t.take(&mut v).unwrap();
        v.set_binary(vr::IMAGE, &image(1, 1.5, [320, 240]));
        t.take(&mut v).unwrap();
        let x = v.real(vr::X_CAMERA);
        // 1.5 px right at the principal point: 1.5 px * 375 mm / 923.365 px
        assert!((x - 1.5 * 0.375 / 923.365).abs() < 2e-5, "{x}");
        assert_eq!(v.integer(vr::FRAME), 1);
        let memory = t.node.memory();
        t.take(&mut v).unwrap();
        assert_eq!(
            t.node.memory(),
            memory,
            "the same frame is not tracked again"
        );
        v.set_binary(vr::IMAGE, &image(0, 0.0, [320, 240]));
        let e = t.take(&mut v).unwrap_err().message;
        assert!(e.contains("after frame 1"), "{e}");
    }

    #[test]
    fn a_restored_state_tracks_on_as_the_saved_tracker() {
        for mode in ["improved", "seed-lk"] {
            let mut v = Values::from_spec(&Tracker::spec());
            v.set_string(vr::MODE, mode);
            v.set_binary(vr::IMAGE, &image(0, 0.0, [320, 240]));
            let mut a = Tracker::new(&mut v).unwrap();
            for k in 1..4 {
                v.set_binary(vr::IMAGE, &image(k, 0.4 * k as f64, [320, 240]));
                a.take(&mut v).unwrap();
            }
            let mut b = Tracker::restore(&a.save_state().unwrap()).unwrap();
            let mut w = v.clone();
            for k in 4..8 {
                for (t, v) in [(&mut a, &mut v), (&mut b, &mut w)] {
                    v.set_binary(vr::IMAGE, &image(k, 0.4 * k as f64, [320, 240]));
                    t.take(v).unwrap();
                }
            }
            assert_eq!(v, w, "{mode}");
            assert!(Tracker::restore(&[1, 2, 3]).is_err());
        }
    }

    #[test]
    fn parameters_are_checked_by_name() {
        let bad = |f: &dyn Fn(&mut Values)| {
            let mut v = Values::from_spec(&Tracker::spec());
            f(&mut v);
            Tracker::new(&mut v).err().unwrap().message
        };
        assert!(bad(&|v| v.set_string(vr::MODE, "fast")).contains("`mode`"));
        assert!(bad(&|v| v.set_integer(vr::ROI_WIDTH, 400)).contains("roi_width"));
        assert!(bad(&|v| v.set_real(vr::FX, -1.0)).contains("fx"));
        assert!(bad(&|v| v.set_real(vr::DISTANCE, 0.0)).contains("distance"));
        assert!(bad(&|v| v.set_real(vr::LEVER_X, f64::NAN)).contains("lever_x"));
    }
}
