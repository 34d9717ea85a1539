//! Plain CDR (XCDR version 1, little-endian), the encoding rmw_zenoh puts on the wire: Fast-CDR
//! in `DDS_CDR` mode with the host's (little) endianness (rmw_zenoh `detail/cdr.cpp`).
//!
//! A payload starts with the 4-byte encapsulation header `00 01 00 00` (`CDR_LE`, options 0);
//! every primitive is aligned to its own size, counted from the byte after that header.
//! Strings are a `u32` length that counts the terminating NUL, the bytes, then the NUL;
//! sequences are a `u32` element count then the elements. Structures add no padding of their
//! own: their members align themselves.

/// The encapsulation header of a little-endian plain-CDR payload.
pub const ENCAPSULATION_CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why bytes are not a valid CDR payload of the expected type.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    /// The payload ended inside a field.
    #[error("truncated: {field} needs {need} bytes at offset {at}, {have} left")]
    Truncated {
        /// The field being read.
        field: &'static str,
        /// Offset in the payload (header included).
        at: usize,
        /// Bytes the field needs.
        need: usize,
        /// Bytes left.
        have: usize,
    },
    /// Not the little-endian plain-CDR encapsulation.
    #[error("encapsulation header {0:02x?}, expected 00 01 00 00 (CDR little-endian)")]
    Encapsulation([u8; 4]),
    /// A string without its terminating NUL, or not UTF-8.
    #[error("string {field} at offset {at}: {reason}")]
    BadString {
        /// The field being read.
        field: &'static str,
        /// Offset of its length word.
        at: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A `bool` byte other than 0 or 1.
    #[error("bool {field} at offset {at} is {value}, not 0 or 1")]
    BadBool {
        /// The field being read.
        field: &'static str,
        /// Offset of the byte.
        at: usize,
        /// The byte.
        value: u8,
    },
    /// Bytes left over after the message.
    #[error("{0} bytes after the end of the message")]
    Trailing(usize),
}

/// Appends CDR fields to a byte buffer that starts with the encapsulation header.
#[derive(Clone, Debug)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// An empty payload: the encapsulation header alone.
    pub fn new() -> Self {
        Self::reuse(Vec::new())
    }

    /// Like [`new`](Self::new), writing into `buf` (cleared; its capacity is kept).
    pub fn reuse(mut buf: Vec<u8>) -> Self {
        buf.clear();
        buf.extend_from_slice(&ENCAPSULATION_CDR_LE);
        CdrWriter { buf }
    }

    /// The payload written so far, header included.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    /// Zero padding up to a multiple of `n` from the end of the header.
    fn align(&mut self, n: usize) {
        let body = self.buf.len() - ENCAPSULATION_CDR_LE.len();
        let pad = (n - body % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// An `octet` / `uint8`.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// A `boolean`: one byte, 0 or 1.
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `uint32` (also every string length and sequence count).
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A string length or sequence count. Messages longer than 4 GiB cannot be written in CDR;
    /// this crate never builds one.
    pub fn count(&mut self, n: usize) {
        self.u32(u32::try_from(n).expect("CDR sequence longer than u32::MAX"));
    }

    /// A `string`: length counting the NUL, bytes, NUL.
    pub fn string(&mut self, s: &str) {
        self.count(s.len() + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// A `sequence<uint8>`.
    pub fn bytes(&mut self, b: &[u8]) {
        self.count(b.len());
        self.buf.extend_from_slice(b);
    }
}

/// Reads CDR fields from a payload, checking every length against the bytes present (so a
/// malformed payload gives an error, never a panic or a huge allocation).
#[derive(Clone, Debug)]
pub struct CdrReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> CdrReader<'a> {
    /// Checks the encapsulation header and starts after it.
    pub fn new(bytes: &'a [u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader { bytes, pos: 0 };
        let head = r.take("encapsulation header", 4)?;
        if head != ENCAPSULATION_CDR_LE {
            return Err(CdrError::Encapsulation([
                head[0], head[1], head[2], head[3],
            ]));
        }
        Ok(r)
    }

    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// Succeeds if every byte was read.
    pub fn finish(self) -> Result<(), CdrError> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(CdrError::Trailing(n)),
        }
    }

    fn take(&mut self, field: &'static str, need: usize) -> Result<&'a [u8], CdrError> {
        let have = self.remaining();
        if need > have {
            return Err(CdrError::Truncated {
                field,
                at: self.pos,
                need,
                have,
            });
        }
        let s = &self.bytes[self.pos..self.pos + need];
        self.pos += need;
        Ok(s)
    }

    fn align(&mut self, field: &'static str, n: usize) -> Result<(), CdrError> {
        let body = self.pos - ENCAPSULATION_CDR_LE.len();
        self.take(field, (n - body % n) % n).map(|_| ())
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], CdrError> {
        self.align(field, N)?;
        let mut a = [0; N];
        a.copy_from_slice(self.take(field, N)?);
        Ok(a)
    }

    /// An `octet` / `uint8`.
    pub fn u8(&mut self, field: &'static str) -> Result<u8, CdrError> {
        Ok(self.take(field, 1)?[0])
    }

    /// A `boolean`.
    pub fn bool(&mut self, field: &'static str) -> Result<bool, CdrError> {
        let at = self.pos;
        match self.u8(field)? {
            0 => Ok(false),
            1 => Ok(true),
            value => Err(CdrError::BadBool { field, at, value }),
        }
    }

    /// An `int32`.
    pub fn i32(&mut self, field: &'static str) -> Result<i32, CdrError> {
        self.array(field).map(i32::from_le_bytes)
    }

    /// A `uint32`.
    pub fn u32(&mut self, field: &'static str) -> Result<u32, CdrError> {
        self.array(field).map(u32::from_le_bytes)
    }

    /// A `float32`.
    pub fn f32(&mut self, field: &'static str) -> Result<f32, CdrError> {
        self.array(field).map(f32::from_le_bytes)
    }

    /// A `float64`.
    pub fn f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        self.array(field).map(f64::from_le_bytes)
    }

    /// A sequence count, checked against the bytes left: each element takes at least
    /// `min_element_size` bytes, so a count the payload cannot hold is refused before anything
    /// is allocated for it.
    pub fn count(
        &mut self,
        field: &'static str,
        min_element_size: usize,
    ) -> Result<usize, CdrError> {
        let at = self.pos;
        let n = self.u32(field)? as usize;
        let need = n.saturating_mul(min_element_size.max(1));
        if need > self.remaining() {
            return Err(CdrError::Truncated {
                field,
                at,
                need,
                have: self.remaining(),
            });
        }
        Ok(n)
    }

    /// A `string` (UTF-8, NUL-terminated; a zero length is read as the empty string).
    pub fn string(&mut self, field: &'static str) -> Result<String, CdrError> {
        let at = self.pos;
        let n = self.count(field, 1)?;
        if n == 0 {
            return Ok(String::new());
        }
        let raw = self.take(field, n)?;
        let bad = |reason| CdrError::BadString { field, at, reason };
        let (nul, text) = raw.split_last().expect("n > 0");
        if *nul != 0 {
            return Err(bad("no terminating NUL"));
        }
        let text = std::str::from_utf8(text).map_err(|_| bad("not UTF-8"))?;
        if text.contains('\0') {
            return Err(bad("NUL inside the string"));
        }
        Ok(text.to_owned())
    }

    /// A `sequence<uint8>`.
    pub fn bytes(&mut self, field: &'static str) -> Result<Vec<u8>, CdrError> {
        let n = self.count(field, 1)?;
        Ok(self.take(field, n)?.to_vec())
    }
}
