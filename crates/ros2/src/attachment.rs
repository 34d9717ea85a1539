//! The attachment rmw_zenoh requires on every published sample (a subscriber reads its message
//! info from it): rmw_zenoh `detail/attachment_helpers.cpp`, `AttachmentData::serialize_to_zbytes`,
//! serializes with `zenoh::ext::Serializer`, in this order:
//!
//! | bytes | field | zenoh-ext encoding |
//! |---|---|---|
//! | 8 | sequence number | `int64_t`, little-endian; a publisher's first sample is 1 |
//! | 8 | source timestamp | `int64_t`, little-endian, nanoseconds since the Unix epoch |
//! | 1 + 16 | publisher GID | `std::array<uint8_t, 16>`: a sequence, so LEB128 length 16 (`0x10`) then the bytes |
//!
//! (zenoh-cpp `serialization.hxx` writes `std::array` with `__serialize_sequence_with_serializer`,
//! length first; integers little-endian per the Zenoh serialization format.)

/// `RMW_GID_STORAGE_SIZE` in Jazzy.
pub const GID_SIZE: usize = 16;

/// Encoded size: 8 + 8 + 1 + 16.
pub const ATTACHMENT_SIZE: usize = 33;

/// The per-sample metadata rmw_zenoh reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attachment {
    /// Per-publisher counter, from 1.
    pub sequence_number: i64,
    /// When the sample was published, nanoseconds since the Unix epoch.
    pub source_timestamp: i64,
    /// The publisher's GID ([`crate::keys::gid`] of its liveliness token).
    pub gid: [u8; GID_SIZE],
}

/// Bytes that are not an rmw_zenoh attachment.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AttachmentError {
    /// Wrong total size.
    #[error("attachment of {0} bytes, expected {ATTACHMENT_SIZE}")]
    Size(usize),
    /// The GID's sequence length is not 16.
    #[error("attachment GID length byte {0:#04x}, expected 0x10")]
    GidLength(u8),
}

impl Attachment {
    /// The 33 bytes rmw_zenoh writes.
    pub fn encode(&self) -> [u8; ATTACHMENT_SIZE] {
        let mut b = [0; ATTACHMENT_SIZE];
        b[..8].copy_from_slice(&self.sequence_number.to_le_bytes());
        b[8..16].copy_from_slice(&self.source_timestamp.to_le_bytes());
        b[16] = GID_SIZE as u8; // LEB128 of 16 is one byte
        b[17..].copy_from_slice(&self.gid);
        b
    }

    /// Reads what [`encode`](Self::encode) (or rmw_zenoh) wrote.
    pub fn decode(bytes: &[u8]) -> Result<Attachment, AttachmentError> {
        if bytes.len() != ATTACHMENT_SIZE {
            return Err(AttachmentError::Size(bytes.len()));
        }
        if bytes[16] != GID_SIZE as u8 {
            return Err(AttachmentError::GidLength(bytes[16]));
        }
        let word = |at: usize| {
            let mut w = [0; 8];
            w.copy_from_slice(&bytes[at..at + 8]);
            i64::from_le_bytes(w)
        };
        let mut gid = [0; GID_SIZE];
        gid.copy_from_slice(&bytes[17..]);
        Ok(Attachment {
            sequence_number: word(0),
            source_timestamp: word(8),
            gid,
        })
    }
}
