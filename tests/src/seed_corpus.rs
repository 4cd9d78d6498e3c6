//! Reads the packed fuzz corpora, `fuzz/corpus/<target>_seed_corpus.zip` (the OSS-Fuzz
//! seed-corpus convention; `fuzz/pack-corpora.py` writes them): a ZIP archive of plain files,
//! stored or deflated. Every entry's size and CRC-32 are checked, so a damaged archive fails
//! loudly instead of replaying less.

use std::io::Read;
use std::path::Path;

/// The suffix of a target's archive after its name.
pub const SUFFIX: &str = "_seed_corpus.zip";

fn u16_at(b: &[u8], at: usize) -> Result<usize, String> {
    b.get(at..at + 2)
        .map(|s| usize::from(u16::from_le_bytes([s[0], s[1]])))
        .ok_or_else(|| format!("truncated at byte {at}"))
}

fn u32_at(b: &[u8], at: usize) -> Result<usize, String> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]) as usize)
        .ok_or_else(|| format!("truncated at byte {at}"))
}

fn sig(b: &[u8], at: usize, expected: u32) -> Result<(), String> {
    if u32_at(b, at)? as u32 == expected {
        Ok(())
    } else {
        Err(format!("no ZIP record 0x{expected:08x} at byte {at}"))
    }
}

/// Every entry of the ZIP archive `bytes`: name and content, in the archive's order.
pub fn entries(bytes: &[u8]) -> Result<Vec<(String, Vec<u8>)>, String> {
    const EOCD: u32 = 0x0605_4b50;
    let eocd = (0..=bytes.len().saturating_sub(22))
        .rev()
        .take(65_557)
        .find(|&i| u32_at(bytes, i).is_ok_and(|s| s as u32 == EOCD))
        .ok_or("no end-of-central-directory record (not a ZIP archive)")?;
    let count = u16_at(bytes, eocd + 10)?;
    let mut at = u32_at(bytes, eocd + 16)?;
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        sig(bytes, at, 0x0201_4b50)?;
        let method = u16_at(bytes, at + 10)?;
        let crc = u32_at(bytes, at + 16)? as u32;
        let packed = u32_at(bytes, at + 20)?;
        let size = u32_at(bytes, at + 24)?;
        let (n, e, c) = (
            u16_at(bytes, at + 28)?,
            u16_at(bytes, at + 30)?,
            u16_at(bytes, at + 32)?,
        );
        let local = u32_at(bytes, at + 42)?;
        let name = bytes
            .get(at + 46..at + 46 + n)
            .ok_or("truncated entry name")?;
        let name = String::from_utf8_lossy(name).into_owned();
        at += 46 + n + e + c;
        sig(bytes, local, 0x0403_4b50)?;
        let start = local + 30 + u16_at(bytes, local + 26)? + u16_at(bytes, local + 28)?;
        let data = bytes
            .get(start..start + packed)
            .ok_or_else(|| format!("{name}: truncated data"))?;
        let content = match method {
            0 => data.to_vec(),
            8 => {
                let mut v = Vec::with_capacity(size);
                flate2::read::DeflateDecoder::new(data)
                    .read_to_end(&mut v)
                    .map_err(|e| format!("{name}: {e}"))?;
                v
            }
            m => {
                return Err(format!(
                    "{name}: compression method {m} (only stored and deflate)"
                ))
            }
        };
        let mut check = flate2::Crc::new();
        check.update(&content);
        if content.len() != size || check.sum() != crc {
            return Err(format!("{name}: size or CRC-32 does not match"));
        }
        out.push((name, content));
    }
    Ok(out)
}

/// The inputs of `dir/<target>_seed_corpus.zip`, sorted by name (none if there is no archive).
///
/// # Panics
/// If the archive cannot be read or is damaged.
pub fn inputs(dir: &Path, target: &str) -> Vec<(String, Vec<u8>)> {
    let path = dir.join(format!("{target}{SUFFIX}"));
    let Ok(bytes) = std::fs::read(&path) else {
        return Vec::new();
    };
    let mut all = entries(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    all.sort_by(|a, b| a.0.cmp(&b.0));
    all
}
