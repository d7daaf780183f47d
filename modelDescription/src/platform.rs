//! FMU platform folders and the machine a binary is built for.
//!
//! An FMU carries one shared library per platform in `binaries/<folder>/<modelIdentifier>.<ext>`
//! (FMI 2.0 section 2.4; FMI 2.0.4 and FMI 3.0 name platforms other than the classic five with
//! `<arch>-<os>` tuples, so aarch64 Linux is `aarch64-linux`). Some tools (FMPy, OpenModelica)
//! put an aarch64 library in `linux64`; a host on aarch64 reads `aarch64-linux` first and takes
//! `linux64` only when the library there really is an aarch64 ELF. The file header says which
//! machine a binary is for: ELF `e_machine`, PE `Machine`, Mach-O `cputype`. FMI 3.0 names
//! every folder by its tuple ([`FMI3_KNOWN`]: `x86_64-linux`, `x86_64-windows`, ...).

use std::io::Read;
use std::path::Path;

/// The container format of a shared library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Elf,
    Pe,
    MachO,
}

/// The instruction set a binary is built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Machine {
    X86_64,
    Aarch64,
    X86,
    /// Any other machine code (the number from the header).
    Other(u32),
}

/// What a binary's header declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BinaryKind {
    pub format: Format,
    pub machine: Machine,
}

impl std::fmt::Display for BinaryKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let format = match self.format {
            Format::Elf => "ELF",
            Format::Pe => "PE",
            Format::MachO => "Mach-O",
        };
        match self.machine {
            Machine::X86_64 => write!(f, "{format} x86-64"),
            Machine::Aarch64 => write!(f, "{format} aarch64"),
            Machine::X86 => write!(f, "{format} x86 (32 bit)"),
            Machine::Other(n) => write!(f, "{format} machine {n:#x}"),
        }
    }
}

/// One platform folder of an FMU: its name, the library extension and the binary it must hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    pub folder: &'static str,
    pub ext: &'static str,
    pub kind: BinaryKind,
}

const fn platform(
    folder: &'static str,
    ext: &'static str,
    format: Format,
    machine: Machine,
) -> Platform {
    Platform {
        folder,
        ext,
        kind: BinaryKind { format, machine },
    }
}

pub const LINUX64: Platform = platform("linux64", "so", Format::Elf, Machine::X86_64);
pub const WIN64: Platform = platform("win64", "dll", Format::Pe, Machine::X86_64);
pub const DARWIN64: Platform = platform("darwin64", "dylib", Format::MachO, Machine::X86_64);
pub const AARCH64_LINUX: Platform = platform("aarch64-linux", "so", Format::Elf, Machine::Aarch64);
pub const AARCH64_DARWIN: Platform =
    platform("aarch64-darwin", "dylib", Format::MachO, Machine::Aarch64);
/// `linux64` as FMPy and OpenModelica use it on aarch64: an aarch64 ELF in the classic folder.
pub const LINUX64_AARCH64: Platform = platform("linux64", "so", Format::Elf, Machine::Aarch64);
/// `darwin64` holding an arm64 (or universal) library, as most macOS tools ship it.
pub const DARWIN64_AARCH64: Platform =
    platform("darwin64", "dylib", Format::MachO, Machine::Aarch64);

/// Every platform folder the suite knows, by name (the packager accepts these).
pub const KNOWN: [Platform; 5] = [LINUX64, WIN64, DARWIN64, AARCH64_LINUX, AARCH64_DARWIN];

/// FMI 3.0's folders: every platform is an `<arch>-<os>` tuple (FMI 3.0 section 2.5.1).
pub const X86_64_LINUX: Platform = platform("x86_64-linux", "so", Format::Elf, Machine::X86_64);
pub const X86_64_WINDOWS: Platform = platform("x86_64-windows", "dll", Format::Pe, Machine::X86_64);
pub const X86_64_DARWIN: Platform =
    platform("x86_64-darwin", "dylib", Format::MachO, Machine::X86_64);

/// Every FMI 3.0 platform folder the suite knows.
pub const FMI3_KNOWN: [Platform; 5] = [
    X86_64_LINUX,
    X86_64_WINDOWS,
    X86_64_DARWIN,
    AARCH64_LINUX,
    AARCH64_DARWIN,
];

/// The FMI 3.0 folder for the binary an FMI 2.0 folder holds (`linux64` -> `x86_64-linux`,
/// `win64` -> `x86_64-windows`, `aarch64-linux` stays), so one build fills both archives.
pub fn fmi3_platform(p: &Platform) -> Option<Platform> {
    FMI3_KNOWN
        .iter()
        .copied()
        .find(|q| q.kind == p.kind && q.ext == p.ext)
}

/// The FMI 3.0 folders a host on this machine may load from, in the order it tries them.
pub fn host3() -> &'static [Platform] {
    #[cfg(all(target_os = "linux", target_arch = "x86_64"))]
    return &[X86_64_LINUX];
    #[cfg(all(target_os = "linux", target_arch = "aarch64"))]
    return &[AARCH64_LINUX];
    #[cfg(all(target_os = "windows", target_arch = "x86_64"))]
    return &[X86_64_WINDOWS];
    #[cfg(all(target_os = "macos", target_arch = "x86_64"))]
    return &[X86_64_DARWIN];
    #[cfg(all(target_os = "macos", target_arch = "aarch64"))]
    return &[AARCH64_DARWIN];
    #[allow(unreachable_code)]
    &[]
}

/// The platform named `folder`, if the suite knows it.
pub fn by_folder(folder: &str) -> Option<Platform> {
    KNOWN.iter().copied().find(|p| p.folder == folder)
}

/// The folders a host on this machine may load from, in the order it tries them.
pub fn host() -> &'static [Platform] {
    #[cfg(all(target_os = "linux", target_arch = "x86_64"))]
    return &[LINUX64];
    #[cfg(all(target_os = "linux", target_arch = "aarch64"))]
    return &[AARCH64_LINUX, LINUX64_AARCH64];
    #[cfg(all(target_os = "windows", target_arch = "x86_64"))]
    return &[WIN64];
    #[cfg(all(target_os = "macos", target_arch = "x86_64"))]
    return &[DARWIN64];
    #[cfg(all(target_os = "macos", target_arch = "aarch64"))]
    return &[AARCH64_DARWIN, DARWIN64_AARCH64];
    #[allow(unreachable_code)]
    &[]
}

/// What the header of a shared library declares, `None` when it is none of ELF, PE, Mach-O.
pub fn binary_kind(head: &[u8]) -> Option<BinaryKind> {
    let u16le = |o: usize| head.get(o..o + 2).map(|b| u16::from_le_bytes([b[0], b[1]]));
    let u32le = |o: usize| {
        head.get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    if head.starts_with(b"\x7fELF") {
        // EI_CLASS (32 / 64 bit), EI_DATA (byte order) and EI_VERSION must be valid and the
        // whole header present, else it is no ELF file (a corrupt one is the loader's to name)
        let header_len = match head.get(4) {
            Some(1) => 52,
            Some(2) => 64,
            _ => return None,
        };
        if !matches!(head.get(5), Some(1 | 2)) || head.get(6) != Some(&1) || head.len() < header_len
        {
            return None;
        }
        // e_machine at offset 18, in the byte order EI_DATA (offset 5) names
        let b = head.get(18..20)?;
        let m = if head.get(5) == Some(&2) {
            u16::from_be_bytes([b[0], b[1]])
        } else {
            u16::from_le_bytes([b[0], b[1]])
        };
        let machine = match m {
            0x3e => Machine::X86_64,
            0xb7 => Machine::Aarch64,
            0x03 => Machine::X86,
            n => Machine::Other(n.into()),
        };
        return Some(BinaryKind {
            format: Format::Elf,
            machine,
        });
    }
    if head.starts_with(b"MZ") {
        // e_lfanew at 0x3c points at "PE\0\0", followed by the COFF Machine field
        let pe = u32le(0x3c)? as usize;
        if head.get(pe..pe + 4)? != b"PE\0\0" {
            return None;
        }
        let machine = match u16le(pe + 4)? {
            0x8664 => Machine::X86_64,
            0xaa64 => Machine::Aarch64,
            0x014c => Machine::X86,
            n => Machine::Other(n.into()),
        };
        return Some(BinaryKind {
            format: Format::Pe,
            machine,
        });
    }
    if head.starts_with(&[0xcf, 0xfa, 0xed, 0xfe]) {
        // 64-bit Mach-O, little endian; cputype follows the magic
        let machine = match u32le(4)? {
            0x0100_0007 => Machine::X86_64,
            0x0100_000c => Machine::Aarch64,
            n => Machine::Other(n),
        };
        return Some(BinaryKind {
            format: Format::MachO,
            machine,
        });
    }
    None
}

/// [`binary_kind`] of a file (its first 4 KiB hold every header field read).
pub fn file_kind(path: &Path) -> std::io::Result<Option<BinaryKind>> {
    let mut head = Vec::with_capacity(4096);
    std::fs::File::open(path)?
        .take(4096)
        .read_to_end(&mut head)?;
    Ok(binary_kind(&head))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn elf(machine: u16) -> Vec<u8> {
        let mut h = vec![0u8; 64];
        h[..4].copy_from_slice(b"\x7fELF");
        h[4] = 2; // 64 bit
        h[5] = 1; // little endian
        h[6] = 1; // EI_VERSION
        h[18..20].copy_from_slice(&machine.to_le_bytes());
        h
    }

    fn pe(machine: u16) -> Vec<u8> {
        let mut h = vec![0u8; 0x100];
        h[..2].copy_from_slice(b"MZ");
        h[0x3c..0x40].copy_from_slice(&0x80u32.to_le_bytes());
        h[0x80..0x84].copy_from_slice(b"PE\0\0");
        h[0x84..0x86].copy_from_slice(&machine.to_le_bytes());
        h
    }

    #[test]
    fn headers_name_their_machine() {
        assert_eq!(binary_kind(&elf(0x3e)), Some(LINUX64.kind));
        assert_eq!(binary_kind(&elf(0xb7)), Some(AARCH64_LINUX.kind));
        assert_eq!(binary_kind(&pe(0x8664)), Some(WIN64.kind));
        assert_eq!(
            binary_kind(&pe(0xaa64)).map(|k| k.machine),
            Some(Machine::Aarch64)
        );
        let mut macho = vec![0xcf, 0xfa, 0xed, 0xfe];
        macho.extend_from_slice(&0x0100_000cu32.to_le_bytes());
        assert_eq!(binary_kind(&macho), Some(AARCH64_DARWIN.kind));
        // a big-endian ELF reads e_machine in its own byte order
        let mut be = elf(0);
        be[5] = 2;
        be[18..20].copy_from_slice(&0xb7u16.to_be_bytes());
        assert_eq!(binary_kind(&be).map(|k| k.machine), Some(Machine::Aarch64));
    }

    #[test]
    fn truncated_or_foreign_headers_are_none() {
        assert_eq!(binary_kind(b"\x7fELF"), None);
        // the magic followed by junk (no valid class, byte order, version, or too short)
        assert_eq!(binary_kind(b"\x7fELF this is not a library"), None);
        let mut short = elf(0x3e);
        short.truncate(40);
        assert_eq!(binary_kind(&short), None);
        assert_eq!(binary_kind(b"MZ"), None);
        let mut bad_pe = pe(0x8664);
        bad_pe[0x80] = b'X';
        assert_eq!(binary_kind(&bad_pe), None);
        assert_eq!(binary_kind(b"#!/bin/sh\n"), None);
    }

    #[test]
    fn the_host_reads_its_own_binaries() {
        let this = std::env::current_exe().unwrap();
        let kind = file_kind(&this)
            .unwrap()
            .expect("the test binary has a known header");
        assert!(
            host().iter().any(|p| p.kind == kind),
            "this test binary is {kind}, which no host folder {:?} accepts",
            host()
        );
        assert_eq!(by_folder("win64"), Some(WIN64));
        assert_eq!(by_folder("linux32"), None);
        assert_eq!(
            host3().first().map(|p| p.kind),
            host().first().map(|p| p.kind),
            "the FMI 3.0 folder of this machine holds the same binary"
        );
    }

    #[test]
    fn every_fmi2_folder_has_its_fmi3_tuple() {
        let names: Vec<_> = KNOWN
            .iter()
            .map(|p| fmi3_platform(p).map(|q| q.folder))
            .collect();
        assert_eq!(
            names,
            [
                Some("x86_64-linux"),
                Some("x86_64-windows"),
                Some("x86_64-darwin"),
                Some("aarch64-linux"),
                Some("aarch64-darwin")
            ]
        );
        assert_eq!(
            fmi3_platform(&LINUX64_AARCH64).map(|q| q.folder),
            Some("aarch64-linux")
        );
    }
}
