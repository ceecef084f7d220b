//! [`FixedVec`]: an inline array with a length, `#[repr(C)]`, for bus messages and hard-loop state.
//!
//! Unlike `heapless::Vec`, its layout is fixed (`len` first, then all `N` slots), so it can sit in
//! a shared-memory message. Operations that can fail hand the value back, as heapless does:
//!
//! ```
//! use rt_core::FixedVec;
//! let mut v: FixedVec<u32, 2> = FixedVec::new();
//! v.push(1).unwrap();
//! v.push(2).unwrap();
//! assert_eq!(v.push(3).unwrap_err().0, 3); // full: 3 comes back, nothing is lost
//! assert_eq!(v.as_slice(), &[1, 2]);
//! ```

use crate::Plain;

/// A capacity was exceeded; the value that did not fit comes back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CapacityError<T>(pub T);

impl<T> core::fmt::Display for CapacityError<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("fixed capacity exceeded")
    }
}

/// Up to `N` values stored inline. Slots past `len` hold `T::default()`.
///
/// The length is a `u32` (not `usize`) so the layout is the same on every target. A length read
/// from another process is never trusted: [`FixedVec::as_slice`] clamps it to `N`.
#[repr(C)]
#[derive(Clone, Copy, PartialEq)]
pub struct FixedVec<T: Copy, const N: usize> {
    len: u32,
    items: [T; N],
}

// SAFETY: `#[repr(C)]` of a u32 and an array of plain values; any `len` bit pattern is valid
// because every reader clamps it to `N`.
unsafe impl<T: Plain, const N: usize> Plain for FixedVec<T, N> {}

impl<T: Copy + Default, const N: usize> Default for FixedVec<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Copy + Default, const N: usize> FixedVec<T, N> {
    /// An empty vector.
    pub fn new() -> Self {
        FixedVec {
            len: 0,
            items: [T::default(); N],
        }
    }

    /// Copies `values` in; hands back the first value that does not fit (the rest are not copied).
    pub fn from_slice(values: &[T]) -> Result<Self, CapacityError<T>> {
        let mut v = Self::new();
        for &x in values {
            v.push(x)?;
        }
        Ok(v)
    }

    /// Removes every element.
    pub fn clear(&mut self) {
        self.items = [T::default(); N];
        self.len = 0;
    }
}

impl<T: Copy, const N: usize> FixedVec<T, N> {
    /// The capacity `N`.
    pub const CAPACITY: usize = N;

    /// Appends `value`, or hands it back when full.
    pub fn push(&mut self, value: T) -> Result<(), CapacityError<T>> {
        let len = self.len();
        if len >= N {
            return Err(CapacityError(value));
        }
        self.items[len] = value;
        self.len = (len + 1) as u32;
        Ok(())
    }

    /// Number of elements (clamped to `N`, whatever the stored length says).
    pub fn len(&self) -> usize {
        (self.len as usize).min(N)
    }

    /// `true` when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `true` when the stored length is larger than the capacity (a corrupt message).
    pub fn length_is_corrupt(&self) -> bool {
        self.len as usize > N
    }

    /// The elements.
    pub fn as_slice(&self) -> &[T] {
        &self.items[..self.len()]
    }

    /// The elements, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        let len = self.len();
        &mut self.items[..len]
    }

    /// An element, or `None` past the end.
    pub fn get(&self, index: usize) -> Option<&T> {
        self.as_slice().get(index)
    }

    /// Iterates over the elements.
    pub fn iter(&self) -> core::slice::Iter<'_, T> {
        self.as_slice().iter()
    }
}

impl<T: Copy + core::fmt::Debug, const N: usize> core::fmt::Debug for FixedVec<T, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

impl<'a, T: Copy, const N: usize> IntoIterator for &'a FixedVec<T, N> {
    type Item = &'a T;
    type IntoIter = core::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Serialised as a sequence of its `len` elements (compact in logs, and not bound by serde's
/// 32-element limit on arrays). Deserialising more than `N` elements is an error, not a truncation.
#[cfg(feature = "serde")]
mod serde_impl {
    use super::FixedVec;
    use core::marker::PhantomData;
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::ser::SerializeSeq;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    impl<T: Copy + Serialize, const N: usize> Serialize for FixedVec<T, N> {
        fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            let mut seq = serializer.serialize_seq(Some(self.len()))?;
            for item in self.as_slice() {
                seq.serialize_element(item)?;
            }
            seq.end()
        }
    }

    struct FixedVecVisitor<T, const N: usize>(PhantomData<T>);

    impl<'de, T: Copy + Default + Deserialize<'de>, const N: usize> Visitor<'de>
        for FixedVecVisitor<T, N>
    {
        type Value = FixedVec<T, N>;

        fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            write!(f, "a sequence of at most {N} elements")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut v = FixedVec::new();
            while let Some(item) = seq.next_element()? {
                if v.push(item).is_err() {
                    return Err(A::Error::custom(format_args!(
                        "more than {N} elements for a fixed capacity of {N}"
                    )));
                }
            }
            Ok(v)
        }
    }

    impl<'de, T: Copy + Default + Deserialize<'de>, const N: usize> Deserialize<'de>
        for FixedVec<T, N>
    {
        fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            deserializer.deserialize_seq(FixedVecVisitor::<T, N>(PhantomData))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_hands_back_when_full() {
        let mut v: FixedVec<u8, 3> = FixedVec::new();
        for i in 0..3 {
            v.push(i).unwrap();
        }
        assert_eq!(v.push(9), Err(CapacityError(9)));
        assert_eq!(v.as_slice(), &[0, 1, 2]);
        assert_eq!(FixedVec::<u8, 2>::from_slice(&[1, 2, 3]).unwrap_err().0, 3);
    }

    #[test]
    fn corrupt_length_is_clamped_not_trusted() {
        let mut v: FixedVec<u8, 2> = FixedVec::new();
        v.len = 1000;
        assert!(v.length_is_corrupt());
        assert_eq!(v.len(), 2);
        assert_eq!(v.as_slice().len(), 2);
        assert_eq!(v.push(1), Err(CapacityError(1)));
    }
}
