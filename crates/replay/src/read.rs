//! Reading a recording's text files: a file that is not UTF-8 is an error naming the line and
//! byte where it stops being so.

use crate::ReplayError;
use std::path::Path;

/// The text of `path`.
pub(crate) fn read_text(path: &Path) -> Result<String, ReplayError> {
    let bytes = std::fs::read(path).map_err(|source| ReplayError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        ReplayError::Malformed {
            path: path.to_path_buf(),
            line,
            field: "text".into(),
            message: format!(
                "not UTF-8 at byte {at} (0x{:02x}): a recording's files are text",
                bytes[at]
            ),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_utf8_byte_is_named_with_its_line_and_offset() {
        let p = std::env::temp_dir().join(format!("setloc-utf8-{}.txt", std::process::id()));
        std::fs::write(&p, b"a,b\n1,2\n3,\xff\n").unwrap();
        let e = read_text(&p).unwrap_err().to_string();
        std::fs::remove_file(&p).unwrap();
        assert!(
            e.contains(":3:") && e.contains("byte 10") && e.contains("0xff"),
            "{e}"
        );
    }
}
