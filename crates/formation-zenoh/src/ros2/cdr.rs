//! A small, defensive reader and writer of plain CDR (OMG CDR as XCDR1 with an
//! RTPS encapsulation header), the serialization `rmw_zenoh` uses for ROS 2
//! messages (Fast-CDR in `DDS_CDR` mode).
//!
//! **Layout.** A payload starts with the 4-byte encapsulation header: two bytes
//! of representation identifier, `00 01` (`CDR_LE`, little endian) or `00 00`
//! (`CDR_BE`, big endian — read, never written), then two bytes of options,
//! which are not interpreted. Any other identifier (parameter lists, XCDR2…) is
//! refused. The body follows at byte 4, and **alignment counts from the body**:
//! a primitive of `n` bytes starts at a multiple of `n` after byte 4, with
//! padding bytes (of any value) before it. Here: `int32`/`uint32` align to 4,
//! `float64` to 8 (XCDR1; XCDR2 would align it to 4). A string is a `uint32`
//! length that counts its NUL terminator, then its bytes and the NUL (no
//! alignment of its own after the length). A fixed array is its elements back
//! to back, the first one aligned.
//!
//! **Errors.** [`Reader`] never panics and never allocates more than a
//! string's bound: every failure is a [`CdrError`] naming what was wrong and
//! the byte offset from the start of the payload (the header is bytes 0..4).
//!
//! **Trailing bytes.** [`Reader::finish`] allows at most 3 bytes after the
//! last field, of any value: the padding to a 4-byte boundary that some
//! writers add (the header's options then count it); more is an error, as it
//! is the sign of a payload of another type.

use thiserror::Error;

/// Length of the encapsulation header.
pub const HEADER_LEN: usize = 4;
/// The encapsulation header this module writes: `CDR_LE`, no options.
pub const CDR_LE_HEADER: [u8; HEADER_LEN] = [0x00, 0x01, 0x00, 0x00];
/// The most trailing bytes [`Reader::finish`] accepts (padding to 4 bytes).
pub const MAX_TRAILING: usize = 3;

/// What was wrong with a CDR payload, and where (byte offsets count from the
/// start of the payload, the encapsulation header included).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CdrError {
    /// Fewer than 4 bytes: not even an encapsulation header.
    #[error("payload of {len} bytes is shorter than the 4-byte CDR encapsulation header")]
    NoHeader {
        /// Length of the payload.
        len: usize,
    },
    /// A representation identifier other than plain CDR.
    #[error(
        "encapsulation identifier {:02x} {:02x} at byte 0 is not plain CDR: only 00 01 (CDR_LE) and 00 00 (CDR_BE) are read",
        id[0],
        id[1]
    )]
    UnsupportedEncapsulation {
        /// The first two bytes of the payload.
        id: [u8; 2],
    },
    /// The payload ends inside a field (or its alignment padding).
    #[error("truncated at byte {offset}: {what} needs {needed} bytes, {available} left")]
    Truncated {
        /// Where the missing bytes would start.
        offset: usize,
        /// What was being read.
        what: &'static str,
        /// Bytes needed.
        needed: usize,
        /// Bytes left in the payload.
        available: usize,
    },
    /// A string length (NUL included) above the reader's or writer's bound.
    #[error(
        "string at byte {offset} is {len} bytes with its NUL, more than the bound of {max} + 1"
    )]
    StringTooLong {
        /// Offset of the string's length field.
        offset: usize,
        /// The length, NUL terminator included.
        len: usize,
        /// The bound on its characters (the NUL excluded).
        max: usize,
    },
    /// A string whose last byte is not NUL.
    #[error("string at byte {offset} does not end with a NUL byte")]
    StringNotTerminated {
        /// Offset of the string's length field.
        offset: usize,
    },
    /// A string with a NUL byte before its terminator.
    #[error("string at byte {offset} has a NUL byte before its end")]
    StringEmbeddedNul {
        /// Offset of the string's length field.
        offset: usize,
    },
    /// A string that is not UTF-8.
    #[error("string at byte {offset} is not UTF-8")]
    StringNotUtf8 {
        /// Offset of the string's length field.
        offset: usize,
    },
    /// A NaN or an infinity where a finite value is required.
    #[error("{field} at byte {offset} is {value}, not a finite number")]
    NonFinite {
        /// Offset of the value.
        offset: usize,
        /// Its field, as in the message definition.
        field: &'static str,
        /// The value read.
        value: f64,
    },
    /// More than [`MAX_TRAILING`] bytes after the last field.
    #[error(
        "{count} bytes left after the message ends at byte {offset} (at most 3 bytes of padding are allowed)"
    )]
    TrailingBytes {
        /// Where the message ended.
        offset: usize,
        /// Bytes left.
        count: usize,
    },
}

/// Reads a CDR payload field by field, in the order of the message definition.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl<'a> Reader<'a> {
    /// Reads the encapsulation header of `payload`; the reader then stands at
    /// byte 4, the start of the body.
    pub fn new(payload: &'a [u8]) -> Result<Self, CdrError> {
        let Some(header) = payload.first_chunk::<HEADER_LEN>() else {
            return Err(CdrError::NoHeader { len: payload.len() });
        };
        let big_endian = match [header[0], header[1]] {
            [0x00, 0x01] => false,
            [0x00, 0x00] => true,
            id => return Err(CdrError::UnsupportedEncapsulation { id }),
        };
        Ok(Self {
            bytes: payload,
            pos: HEADER_LEN,
            big_endian,
        })
    }

    /// The offset of the next byte to read, from the start of the payload.
    pub fn offset(&self) -> usize {
        self.pos
    }

    /// Skips the padding before a primitive of `N` bytes, then takes it.
    fn take<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], CdrError> {
        let padding = (N - (self.pos - HEADER_LEN) % N) % N;
        let available = self.bytes.len() - self.pos;
        if available < padding + N {
            return Err(CdrError::Truncated {
                offset: self.pos,
                what,
                needed: padding + N,
                available,
            });
        }
        let start = self.pos + padding;
        self.pos = start + N;
        let mut out = [0u8; N];
        out.copy_from_slice(&self.bytes[start..start + N]);
        Ok(out)
    }

    /// An `int32`.
    pub fn read_i32(&mut self, what: &'static str) -> Result<i32, CdrError> {
        let b = self.take::<4>(what)?;
        Ok(if self.big_endian {
            i32::from_be_bytes(b)
        } else {
            i32::from_le_bytes(b)
        })
    }

    /// A `uint32`.
    pub fn read_u32(&mut self, what: &'static str) -> Result<u32, CdrError> {
        let b = self.take::<4>(what)?;
        Ok(if self.big_endian {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    /// A `float64`, whatever its value.
    pub fn read_f64(&mut self, what: &'static str) -> Result<f64, CdrError> {
        let b = self.take::<8>(what)?;
        Ok(if self.big_endian {
            f64::from_be_bytes(b)
        } else {
            f64::from_le_bytes(b)
        })
    }

    /// A `float64` that must be finite.
    pub fn read_finite_f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        let value = self.read_f64(field)?;
        if value.is_finite() {
            Ok(value)
        } else {
            // The value ended 8 bytes back; its padding is before that.
            Err(CdrError::NonFinite {
                offset: self.pos - 8,
                field,
                value,
            })
        }
    }

    /// A fixed array of `N` `float64`, whatever their values.
    pub fn read_f64_array<const N: usize>(
        &mut self,
        what: &'static str,
    ) -> Result<[f64; N], CdrError> {
        let mut out = [0.0; N];
        for x in &mut out {
            *x = self.read_f64(what)?;
        }
        Ok(out)
    }

    /// A string of at most `max` bytes (its NUL excluded), UTF-8, without a
    /// NUL inside. A length of 0 (no terminator at all, as some writers send
    /// for an empty string) reads as `""`.
    pub fn read_string(&mut self, max: usize, what: &'static str) -> Result<String, CdrError> {
        let len = self.read_u32(what)? as usize;
        let offset = self.pos - 4;
        if len > max.saturating_add(1) {
            return Err(CdrError::StringTooLong { offset, len, max });
        }
        let available = self.bytes.len() - self.pos;
        if available < len {
            return Err(CdrError::Truncated {
                offset: self.pos,
                what,
                needed: len,
                available,
            });
        }
        let raw = &self.bytes[self.pos..self.pos + len];
        self.pos += len;
        let Some((&last, text)) = raw.split_last() else {
            return Ok(String::new());
        };
        if last != 0 {
            return Err(CdrError::StringNotTerminated { offset });
        }
        if text.contains(&0) {
            return Err(CdrError::StringEmbeddedNul { offset });
        }
        match std::str::from_utf8(text) {
            Ok(s) => Ok(s.to_owned()),
            Err(_) => Err(CdrError::StringNotUtf8 { offset }),
        }
    }

    /// Ends the message: at most [`MAX_TRAILING`] bytes may be left.
    pub fn finish(self) -> Result<(), CdrError> {
        let count = self.bytes.len() - self.pos;
        if count > MAX_TRAILING {
            Err(CdrError::TrailingBytes {
                offset: self.pos,
                count,
            })
        } else {
            Ok(())
        }
    }
}

/// Writes a `CDR_LE` payload field by field: the header, then the fields with
/// their alignment padding (zero bytes), nothing after the last one.
#[derive(Debug, Clone)]
pub struct Writer {
    bytes: Vec<u8>,
}

impl Default for Writer {
    fn default() -> Self {
        Self::new()
    }
}

impl Writer {
    /// A payload holding only the `CDR_LE` encapsulation header.
    pub fn new() -> Self {
        Self {
            bytes: CDR_LE_HEADER.to_vec(),
        }
    }

    fn align(&mut self, size: usize) {
        let padding = (size - (self.bytes.len() - HEADER_LEN) % size) % size;
        self.bytes.resize(self.bytes.len() + padding, 0);
    }

    /// An `int32`.
    pub fn write_i32(&mut self, value: i32) {
        self.align(4);
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// A `uint32`.
    pub fn write_u32(&mut self, value: u32) {
        self.align(4);
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// A `float64`.
    pub fn write_f64(&mut self, value: f64) {
        self.align(8);
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// A fixed array of `float64`.
    pub fn write_f64_array(&mut self, values: &[f64]) {
        for &x in values {
            self.write_f64(x);
        }
    }

    /// A string of at most `max` bytes, without a NUL inside: its length
    /// (NUL included), its bytes and the NUL.
    pub fn write_string(&mut self, value: &str, max: usize) -> Result<(), CdrError> {
        self.align(4);
        let offset = self.bytes.len();
        if value.len() > max {
            return Err(CdrError::StringTooLong {
                offset,
                len: value.len() + 1,
                max,
            });
        }
        if value.as_bytes().contains(&0) {
            return Err(CdrError::StringEmbeddedNul { offset });
        }
        let len = u32::try_from(value.len() + 1).map_err(|_| CdrError::StringTooLong {
            offset,
            len: value.len() + 1,
            max,
        })?;
        self.write_u32(len);
        self.bytes.extend_from_slice(value.as_bytes());
        self.bytes.push(0);
        Ok(())
    }

    /// The payload.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alignment_counts_from_the_end_of_the_header() {
        let mut w = Writer::new();
        w.write_u32(1); // body 0..4
        w.write_f64(2.0); // padded to body 8
        let bytes = w.into_bytes();
        assert_eq!(bytes.len(), 4 + 16);
        assert_eq!(&bytes[4..8], &[1, 0, 0, 0]);
        assert_eq!(&bytes[8..12], &[0; 4]);
        assert_eq!(&bytes[12..], &2.0f64.to_le_bytes());
        let mut r = Reader::new(&bytes).unwrap();
        assert_eq!(r.read_u32("a").unwrap(), 1);
        assert_eq!(r.read_f64("b").unwrap(), 2.0);
        assert_eq!(r.offset(), 20);
        r.finish().unwrap();
    }

    #[test]
    fn strings_count_their_nul_and_are_checked() {
        let mut w = Writer::new();
        w.write_string("ab", 8).unwrap();
        w.write_string("", 8).unwrap();
        let bytes = w.into_bytes();
        assert_eq!(&bytes[4..], &[3, 0, 0, 0, b'a', b'b', 0, 0, 1, 0, 0, 0, 0]);
        let mut r = Reader::new(&bytes).unwrap();
        assert_eq!(r.read_string(8, "s").unwrap(), "ab");
        assert_eq!(r.read_string(8, "s").unwrap(), "");
        r.finish().unwrap();

        let body = |b: &[u8]| [&CDR_LE_HEADER[..], b].concat();
        let read = |b: &[u8], max| Reader::new(b).unwrap().read_string(max, "s");
        assert_eq!(read(&body(&[0, 0, 0, 0]), 8), Ok(String::new()));
        assert_eq!(
            read(&body(&[3, 0, 0, 0, b'a', b'b', b'c']), 8),
            Err(CdrError::StringNotTerminated { offset: 4 })
        );
        assert_eq!(
            read(&body(&[3, 0, 0, 0, b'a', 0, 0]), 8),
            Err(CdrError::StringEmbeddedNul { offset: 4 })
        );
        assert_eq!(
            read(&body(&[3, 0, 0, 0, 0xff, 0xfe, 0]), 8),
            Err(CdrError::StringNotUtf8 { offset: 4 })
        );
        assert_eq!(
            read(&body(&[0xff, 0xff, 0xff, 0xff]), 256),
            Err(CdrError::StringTooLong {
                offset: 4,
                len: u32::MAX as usize,
                max: 256
            })
        );
        assert_eq!(
            read(&body(&[9, 0, 0, 0, b'a']), 8),
            Err(CdrError::Truncated {
                offset: 8,
                what: "s",
                needed: 9,
                available: 1
            })
        );
        let mut w = Writer::new();
        assert!(matches!(
            w.write_string("a\0b", 8),
            Err(CdrError::StringEmbeddedNul { .. })
        ));
        assert!(matches!(
            w.write_string("abc", 2),
            Err(CdrError::StringTooLong { len: 4, max: 2, .. })
        ));
    }

    #[test]
    fn headers_endianness_and_trailing_bytes() {
        assert_eq!(
            Reader::new(&[0, 1, 0]).unwrap_err(),
            CdrError::NoHeader { len: 3 }
        );
        let err = Reader::new(&[0, 7, 0, 0]).unwrap_err();
        assert_eq!(err, CdrError::UnsupportedEncapsulation { id: [0, 7] });
        assert!(err.to_string().contains("00 07"), "{err}");

        let be = [0, 0, 0, 0, 0, 0, 0, 7, 0xff, 0xff, 0xff, 0xfe];
        let mut r = Reader::new(&be).unwrap();
        assert_eq!(r.read_u32("a").unwrap(), 7);
        assert_eq!(r.read_i32("b").unwrap(), -2);

        let mut with_padding = CDR_LE_HEADER.to_vec();
        with_padding.extend_from_slice(&[5, 0, 0, 0, 0xaa, 0xbb, 0xcc]);
        let mut r = Reader::new(&with_padding).unwrap();
        r.read_u32("a").unwrap();
        r.finish().unwrap();
        with_padding.push(0);
        let mut r = Reader::new(&with_padding).unwrap();
        r.read_u32("a").unwrap();
        assert_eq!(
            r.finish(),
            Err(CdrError::TrailingBytes {
                offset: 8,
                count: 4
            })
        );
    }

    #[test]
    fn non_finite_values_are_refused_where_required() {
        let mut w = Writer::new();
        w.write_u32(0);
        w.write_f64(f64::NAN);
        let bytes = w.into_bytes();
        let mut r = Reader::new(&bytes).unwrap();
        r.read_u32("a").unwrap();
        let err = r.read_finite_f64("linear.x").unwrap_err();
        assert!(matches!(
            err,
            CdrError::NonFinite {
                offset: 12,
                field: "linear.x",
                ..
            }
        ));
        assert!(err.to_string().contains("linear.x at byte 12"), "{err}");
        let mut r = Reader::new(&bytes).unwrap();
        r.read_u32("a").unwrap();
        assert!(r.read_f64("any").unwrap().is_nan());
    }

    #[test]
    fn truncation_inside_padding_is_reported_where_the_padding_starts() {
        let bytes = [0, 1, 0, 0, 1, 0, 0, 0, 0, 0];
        let mut r = Reader::new(&bytes).unwrap();
        r.read_u32("a").unwrap();
        assert_eq!(
            r.read_f64("b"),
            Err(CdrError::Truncated {
                offset: 8,
                what: "b",
                needed: 12,
                available: 2
            })
        );
    }
}
