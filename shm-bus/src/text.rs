//! [`Text`]: a bounded UTF-8 string stored inline, for instructions and reasons on the bus.

use rt_core::Plain;

/// Up to `N` bytes of UTF-8, inline. Bytes from another process are never trusted:
/// [`Text::as_str`] returns the longest valid UTF-8 prefix of the stored bytes.
///
/// ```
/// use shm_bus::Text;
/// let t: Text<8> = Text::new("push it").unwrap();
/// assert_eq!(t.as_str(), "push it");
/// assert!(Text::<4>::new("too long").is_err()); // refused, not cut
/// assert_eq!(Text::<4>::truncated("ééé").as_str(), "éé"); // cut on a char boundary
/// ```
#[repr(C)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Text<const N: usize> {
    len: u32,
    bytes: [u8; N],
}

// SAFETY: `#[repr(C)]` of a u32 and a byte array; any bit pattern is valid because readers clamp
// the length and validate UTF-8.
unsafe impl<const N: usize> Plain for Text<N> {}

/// The text does not fit; it comes back with its length.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextTooLong {
    /// Bytes the text needs.
    pub len: usize,
    /// Bytes there are.
    pub capacity: usize,
}

impl core::fmt::Display for TextTooLong {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "text of {} bytes exceeds capacity {}",
            self.len, self.capacity
        )
    }
}

impl std::error::Error for TextTooLong {}

impl<const N: usize> Default for Text<N> {
    fn default() -> Self {
        Text {
            len: 0,
            bytes: [0; N],
        }
    }
}

impl<const N: usize> Text<N> {
    /// The text, or an error if it is longer than `N` bytes.
    pub fn new(s: &str) -> Result<Self, TextTooLong> {
        if s.len() > N {
            return Err(TextTooLong {
                len: s.len(),
                capacity: N,
            });
        }
        let mut t = Self::default();
        t.bytes[..s.len()].copy_from_slice(s.as_bytes());
        t.len = s.len() as u32;
        Ok(t)
    }

    /// The longest prefix of `s` that fits, cut on a character boundary.
    pub fn truncated(s: &str) -> Self {
        let mut end = s.len().min(N);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        Self::new(&s[..end]).unwrap_or_default()
    }

    /// The stored text (the valid UTF-8 prefix of the stored bytes).
    pub fn as_str(&self) -> &str {
        let bytes = &self.bytes[..(self.len as usize).min(N)];
        match core::str::from_utf8(bytes) {
            Ok(s) => s,
            // SAFETY: `valid_up_to` is the length of the longest valid UTF-8 prefix.
            Err(e) => unsafe { core::str::from_utf8_unchecked(&bytes[..e.valid_up_to()]) },
        }
    }
}

impl<const N: usize> core::fmt::Debug for Text<N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        core::fmt::Debug::fmt(self.as_str(), f)
    }
}

impl<const N: usize> serde::Serialize for Text<N> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de, const N: usize> serde::Deserialize<'de> for Text<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        Text::new(&s).map_err(serde::de::Error::custom)
    }
}

impl<const N: usize> crate::schema::JsonSchema for Text<N> {
    fn json_schema() -> serde_json::Value {
        serde_json::json!({ "type": "string", "maxLength": N })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corrupt_bytes_from_another_process_do_not_panic() {
        let mut t: Text<4> = Text::new("ab").unwrap();
        t.len = 99;
        assert_eq!(t.as_str().len(), 2 + 2); // clamped to N; NULs are valid UTF-8
        t.bytes = [b'a', 0xff, b'b', b'c'];
        assert_eq!(t.as_str(), "a");
    }

    #[test]
    fn serde_refuses_what_does_not_fit() {
        let t: Text<16> = Text::new("hello").unwrap();
        let json = serde_json::to_string(&t).unwrap();
        assert_eq!(json, "\"hello\"");
        assert!(serde_json::from_str::<Text<3>>(&json).is_err());
    }
}
