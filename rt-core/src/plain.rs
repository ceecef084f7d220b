//! The [`Plain`] marker: data that may be copied byte for byte into another process.

/// Types whose bytes mean the same in any process: `#[repr(C)]` (or a primitive), `Copy`, no
/// pointers, references, handles or `Drop`.
///
/// `shm-bus` only builds zero-copy messages out of `Plain` fields (it checks this at compile time),
/// which is how rt-core's types travel over shared memory without rt-core knowing about iceoryx2.
///
/// Wrong and right, for a field in a bus message:
///
/// ```text
/// pub name: String,          // wrong: a pointer into this process's heap
/// pub name: [u8; 32],        // right: the bytes themselves, with a length beside them
/// pub state: MyEnum,         // wrong: another process may write a byte that is no variant (UB)
/// pub state: u8,             // right: decode with a typed getter that rejects unknown codes
/// ```
///
/// # Safety
///
/// Implement it only for types that are `#[repr(C)]` (or primitives), contain only `Plain` fields,
/// and for which **every bit pattern** of those fields is a valid value (so no `bool`, `char`,
/// enums or references). Another process can write any bytes into shared memory.
pub unsafe trait Plain: Copy + 'static {}

macro_rules! plain_primitives {
    ($($t:ty),*) => { $(
        // SAFETY: primitive integers and floats are valid for every bit pattern and own no memory.
        unsafe impl Plain for $t {}
    )* };
}
plain_primitives!(u8, u16, u32, u64, i8, i16, i32, i64, f32, f64);

// SAFETY: an array of plain values is plain (contiguous, no padding between elements beyond the
// element's own, every bit pattern valid when it is valid for the element).
unsafe impl<T: Plain, const N: usize> Plain for [T; N] {}
