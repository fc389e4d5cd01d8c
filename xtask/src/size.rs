//! `cargo xtask size`: the firmware's footprint, read from the section headers of its ELF.
//!
//! - flash = every allocated section stored in flash: the vector table, `.text`, `.rodata` (the
//!   embedded blob is in `.rodata`) and the initial values of `.data`;
//! - static RAM = `.data` + `.bss` + `.uninit` (the stack is not counted: it is the rest of RAM).
//!
//! A section counts as RAM when it is writable, as flash when it occupies file space (not NOBITS);
//! `.data` is both. The ELF32 little-endian section headers are parsed here directly, so the task needs
//! no binutils. Fails when the goals (32 KiB flash, 8 KiB RAM, 128-byte blob) are exceeded.
//!
//! Then the same for the Rust firmware built for the other shipped robots (their robot files and
//! example blobs), and for the C firmware example of every shipped robot (newlib included; goals
//! 32 KiB flash and 4 KiB static RAM), which installs the GNU Arm toolchain when missing.

use crate::cfirmware::{C_FLASH_GOAL, C_RAM_GOAL};
use crate::qemu::{build_firmware, build_firmware_for, firmware_dir, robot_file};
use anyhow::{Context, Result, ensure};

/// Flash goal (bytes).
pub const FLASH_GOAL: u64 = 32 * 1024;
/// Static RAM goal (bytes).
pub const RAM_GOAL: u64 = 8 * 1024;
/// Blob goal for 3 joints x 6 basis functions (bytes).
pub const BLOB_GOAL: u64 = 128;

const SHF_WRITE: u32 = 1;
const SHF_ALLOC: u32 = 2;
const SHT_NOBITS: u32 = 8;

/// One section header.
#[derive(Debug, Clone)]
pub struct Section {
    /// Its name.
    pub name: String,
    /// `sh_type`.
    pub kind: u32,
    /// `sh_flags`.
    pub flags: u32,
    /// `sh_size`.
    pub size: u64,
}

fn u16_at(b: &[u8], at: usize) -> Result<u16> {
    let s = b.get(at..at + 2).context("ELF truncated")?;
    Ok(u16::from_le_bytes([s[0], s[1]]))
}

fn u32_at(b: &[u8], at: usize) -> Result<u32> {
    let s = b.get(at..at + 4).context("ELF truncated")?;
    Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// The section headers of a little-endian ELF32 file.
///
/// # Errors
/// When the file is not a little-endian ELF32 or is truncated.
pub fn sections(elf: &[u8]) -> Result<Vec<Section>> {
    ensure!(elf.get(..4) == Some(b"\x7fELF"), "not an ELF file");
    ensure!(
        elf.get(4) == Some(&1) && elf.get(5) == Some(&1),
        "not a little-endian ELF32 file"
    );
    let shoff = u32_at(elf, 0x20)? as usize;
    let shentsize = usize::from(u16_at(elf, 0x2E)?);
    let shnum = usize::from(u16_at(elf, 0x30)?);
    let shstrndx = usize::from(u16_at(elf, 0x32)?);
    let header = |i: usize| shoff + i * shentsize;
    let strtab = u32_at(elf, header(shstrndx) + 16)? as usize;
    (0..shnum)
        .map(|i| {
            let h = header(i);
            let name_at = strtab + u32_at(elf, h)? as usize;
            let name = elf
                .get(name_at..)
                .and_then(|s| s.split(|&c| c == 0).next())
                .map(|s| String::from_utf8_lossy(s).into_owned())
                .unwrap_or_default();
            Ok(Section {
                name,
                kind: u32_at(elf, h + 4)?,
                flags: u32_at(elf, h + 8)?,
                size: u64::from(u32_at(elf, h + 20)?),
            })
        })
        .collect()
}

/// `(flash, ram)` bytes of the allocated sections (see the module docs).
pub fn footprint(sections: &[Section]) -> (u64, u64) {
    let (mut flash, mut ram) = (0, 0);
    for s in sections.iter().filter(|s| s.flags & SHF_ALLOC != 0) {
        if s.kind != SHT_NOBITS {
            flash += s.size;
        }
        if s.flags & SHF_WRITE != 0 {
            ram += s.size;
        }
    }
    (flash, ram)
}

/// `cargo xtask size`.
pub fn size() -> Result<()> {
    let elf_path = build_firmware(None)?;
    let elf =
        std::fs::read(&elf_path).with_context(|| format!("cannot read {}", elf_path.display()))?;
    let secs = sections(&elf).with_context(|| format!("parsing {}", elf_path.display()))?;
    for s in secs.iter().filter(|s| s.flags & SHF_ALLOC != 0) {
        println!("section {:<14} {:>6} bytes", s.name, s.size);
    }
    let (flash, ram) = footprint(&secs);
    let blob = firmware_dir().join("skill.bin");
    let blob_len = std::fs::metadata(&blob)
        .with_context(|| format!("cannot stat {}", blob.display()))?
        .len();
    println!("flash: {flash} bytes (goal {FLASH_GOAL})");
    println!("static_ram: {ram} bytes (goal {RAM_GOAL})");
    println!("blob: {blob_len} bytes (goal {BLOB_GOAL})");
    ensure!(flash <= FLASH_GOAL, "flash {flash} exceeds {FLASH_GOAL}");
    ensure!(ram <= RAM_GOAL, "static RAM {ram} exceeds {RAM_GOAL}");
    ensure!(blob_len <= BLOB_GOAL, "blob {blob_len} exceeds {BLOB_GOAL}");

    // The Rust firmware for the other shipped robots.
    let dir = crate::scratch_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for ex in crate::cfirmware::examples()?.iter().skip(1) {
        let name = &ex.robot.name;
        let blob = dir.join(format!("robot-{name}.bin"));
        std::fs::write(&blob, &ex.blob)
            .with_context(|| format!("cannot write {}", blob.display()))?;
        let elf = build_firmware_for(&robot_file(name), &blob)?;
        let (flash, ram) = elf_footprint(&elf)?;
        println!(
            "flash_{name}: {flash} bytes, static_ram_{name}: {ram} bytes, blob {} bytes ({})",
            ex.blob.len(),
            ex.shape
        );
        ensure!(
            flash <= FLASH_GOAL,
            "{name}: flash {flash} exceeds {FLASH_GOAL}"
        );
        ensure!(
            ram <= RAM_GOAL,
            "{name}: static RAM {ram} exceeds {RAM_GOAL}"
        );
    }
    // The C firmware example, per robot.
    for (ex, elf) in crate::cfirmware::build_all()? {
        let name = &ex.robot.name;
        let (flash, ram) = elf_footprint(&elf)?;
        println!(
            "c_flash_{name}: {flash} bytes (goal {C_FLASH_GOAL}), c_static_ram_{name}: {ram} \
             bytes (goal {C_RAM_GOAL})"
        );
        ensure!(
            flash <= C_FLASH_GOAL,
            "{name}: C flash {flash} exceeds {C_FLASH_GOAL}"
        );
        ensure!(
            ram <= C_RAM_GOAL,
            "{name}: C static RAM {ram} exceeds {C_RAM_GOAL}"
        );
    }
    // Leave the default build in place again for `cargo run`.
    build_firmware(None)?;
    Ok(())
}

/// `(flash, ram)` of the ELF file at `path`.
fn elf_footprint(path: &std::path::Path) -> Result<(u64, u64)> {
    let elf = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(footprint(
        &sections(&elf).with_context(|| format!("parsing {}", path.display()))?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sec(name: &str, kind: u32, flags: u32, size: u64) -> Section {
        Section {
            name: name.into(),
            kind,
            flags,
            size,
        }
    }

    #[test]
    fn flash_and_ram_by_section_flags() {
        const PROGBITS: u32 = 1;
        let secs = [
            sec(".vector_table", PROGBITS, SHF_ALLOC, 1024),
            sec(".text", PROGBITS, SHF_ALLOC | 4, 1000),
            sec(".rodata", PROGBITS, SHF_ALLOC, 200),
            sec(".data", PROGBITS, SHF_ALLOC | SHF_WRITE, 16),
            sec(".bss", SHT_NOBITS, SHF_ALLOC | SHF_WRITE, 8),
            sec(".debug_info", PROGBITS, 0, 99_999),
        ];
        assert_eq!(footprint(&secs), (1024 + 1000 + 200 + 16, 16 + 8));
    }

    #[test]
    fn rejects_what_is_not_elf32() {
        assert!(sections(b"not an elf").is_err());
        assert!(sections(b"\x7fELF\x02\x01").is_err());
        assert!(sections(b"\x7fELF\x01\x01").is_err(), "truncated header");
    }
}
