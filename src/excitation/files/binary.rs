//! Little-endian binary streams: the bounds-checked cursor, counts and sizes checked against
//! what the file holds, and fixed-width labels, shared by the `.outb` and `.bts` readers.

use crate::error::{InputError, Result};

pub(super) struct Cursor<'a> {
    pub(super) src: &'a str,
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
}

impl<'a> Cursor<'a> {
    pub(super) fn left(&self) -> usize {
        self.bytes.len() - self.pos
    }

    pub(super) fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        if n > self.left() {
            return Err(InputError::new(
                self.src,
                format!(
                    "the file ends while reading {what}: {n} bytes needed at byte {}, {} left; it \
                     is truncated, or a count in its header is corrupt",
                    self.pos,
                    self.left()
                ),
            )
            .into());
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    pub(super) fn fixed<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }

    pub(super) fn i16(&mut self, what: &str) -> Result<i16> {
        self.fixed(what).map(i16::from_le_bytes)
    }

    pub(super) fn i32(&mut self, what: &str) -> Result<i32> {
        self.fixed(what).map(i32::from_le_bytes)
    }

    pub(super) fn f32(&mut self, what: &str) -> Result<f32> {
        self.fixed(what).map(f32::from_le_bytes)
    }

    pub(super) fn f64(&mut self, what: &str) -> Result<f64> {
        self.fixed(what).map(f64::from_le_bytes)
    }

    /// `count` items of `size` bytes; the product is checked against the bytes left, so no
    /// header count can ask for more memory than the file itself holds.
    pub(super) fn array(&mut self, count: usize, size: usize, what: &str) -> Result<&'a [u8]> {
        match count.checked_mul(size) {
            Some(n) => self.take(n, what),
            None => Err(InputError::new(
                self.src,
                format!("{what} would take more bytes than any file holds: the header is corrupt"),
            )
            .into()),
        }
    }
}

pub(super) fn count(src: &str, v: i32, what: &str, at_least: i32) -> Result<usize> {
    if v < at_least {
        let why = if v < 0 {
            "a negative count: the header is corrupt"
        } else {
            "too few for drivelanes"
        };
        return Err(InputError::new(
            src,
            format!("the header gives {what} = {v} ({why}; at least {at_least} needed)"),
        )
        .into());
    }
    Ok(v as usize)
}

/// The data after the header must be exactly what the header's counts promise: fewer bytes mean
/// truncation, more mean a wrong count, and either would shift every value read.
pub(super) fn exact_size(src: &str, need: Option<usize>, left: usize, promise: &str) -> Result<()> {
    let message = match need {
        Some(n) if n == left => return Ok(()),
        Some(n) if n < left => format!(
            "{} bytes are left over after the {n} bytes of data that {promise} make: a header \
             count is corrupt, or the file is not of this format",
            left - n
        ),
        Some(n) => format!(
            "{promise} make {n} bytes of data, but only {left} follow the header: the file is \
             truncated, or a header count is corrupt"
        ),
        None => format!("{promise} make more bytes than any file holds: a header count is corrupt"),
    };
    Err(InputError::new(src, message).into())
}

pub(super) fn i16s(b: &[u8]) -> impl Iterator<Item = i16> + '_ {
    b.chunks_exact(2).map(|c| i16::from_le_bytes([c[0], c[1]]))
}

pub(super) fn i32s(b: &[u8]) -> impl Iterator<Item = i32> + '_ {
    b.chunks_exact(4)
        .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

pub(super) fn f32s(b: &[u8]) -> impl Iterator<Item = f32> + '_ {
    b.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

pub(super) fn f64s(b: &[u8]) -> impl Iterator<Item = f64> + '_ {
    b.chunks_exact(8).map(|c| {
        let mut a = [0u8; 8];
        a.copy_from_slice(c);
        f64::from_le_bytes(a)
    })
}

/// Fixed-width, blank-padded labels. Anything but printable ASCII means the header counts put
/// the labels in the wrong place.
pub(super) fn labels(src: &str, block: &[u8], width: usize, what: &str) -> Result<Vec<String>> {
    block
        .chunks_exact(width)
        .enumerate()
        .map(|(i, b)| {
            let text = String::from_utf8_lossy(b);
            if b.iter().any(|&x| x != 0 && !(0x20..0x7f).contains(&x)) {
                return Err(InputError::new(
                    src,
                    format!(
                        "{what} {} is not text ({text:?}): the header's counts do not match the \
                         file, which is corrupt",
                        i + 1
                    ),
                )
                .into());
            }
            Ok(text
                .trim_matches(|c: char| c == '\0' || c.is_whitespace())
                .to_string())
        })
        .collect()
}
