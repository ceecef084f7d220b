//! Recipes: the ordered fields of a data package, with their offsets, so that values are read
//! straight out of the received bytes and written straight into the send buffer.

use super::codec::CodecError;
use super::fields::ValueType;

/// Most fields in one recipe.
pub const MAX_FIELDS: usize = 64;

/// A value of a data package.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// BOOL
    Bool(bool),
    /// UINT8
    U8(u8),
    /// UINT32
    U32(u32),
    /// UINT64
    U64(u64),
    /// INT32
    I32(i32),
    /// DOUBLE
    F64(f64),
    /// VECTOR3D
    V3([f64; 3]),
    /// VECTOR6D
    V6([f64; 6]),
    /// VECTOR6INT32
    V6I32([i32; 6]),
    /// VECTOR6UINT32
    V6U32([u32; 6]),
}

impl Value {
    /// The value's type.
    pub fn value_type(&self) -> ValueType {
        match self {
            Value::Bool(_) => ValueType::Bool,
            Value::U8(_) => ValueType::Uint8,
            Value::U32(_) => ValueType::Uint32,
            Value::U64(_) => ValueType::Uint64,
            Value::I32(_) => ValueType::Int32,
            Value::F64(_) => ValueType::Double,
            Value::V3(_) => ValueType::Vector3d,
            Value::V6(_) => ValueType::Vector6d,
            Value::V6I32(_) => ValueType::Vector6Int32,
            Value::V6U32(_) => ValueType::Vector6Uint32,
        }
    }

    /// The zero of a type.
    pub fn zero(t: ValueType) -> Value {
        match t {
            ValueType::Bool => Value::Bool(false),
            ValueType::Uint8 => Value::U8(0),
            ValueType::Uint32 => Value::U32(0),
            ValueType::Uint64 => Value::U64(0),
            ValueType::Int32 => Value::I32(0),
            ValueType::Double => Value::F64(0.0),
            ValueType::Vector3d => Value::V3([0.0; 3]),
            ValueType::Vector6d => Value::V6([0.0; 6]),
            ValueType::Vector6Int32 => Value::V6I32([0; 6]),
            ValueType::Vector6Uint32 => Value::V6U32([0; 6]),
        }
    }

    /// Writes the value big-endian into `out` (exactly its size).
    pub fn write(&self, out: &mut [u8]) {
        fn f6(out: &mut [u8], v: &[f64]) {
            for (i, x) in v.iter().enumerate() {
                out[i * 8..i * 8 + 8].copy_from_slice(&x.to_be_bytes());
            }
        }
        match *self {
            Value::Bool(b) => out[0] = b as u8,
            Value::U8(v) => out[0] = v,
            Value::U32(v) => out.copy_from_slice(&v.to_be_bytes()),
            Value::U64(v) => out.copy_from_slice(&v.to_be_bytes()),
            Value::I32(v) => out.copy_from_slice(&v.to_be_bytes()),
            Value::F64(v) => out.copy_from_slice(&v.to_be_bytes()),
            Value::V3(v) => f6(out, &v),
            Value::V6(v) => f6(out, &v),
            Value::V6I32(v) => {
                for (i, x) in v.iter().enumerate() {
                    out[i * 4..i * 4 + 4].copy_from_slice(&x.to_be_bytes());
                }
            }
            Value::V6U32(v) => {
                for (i, x) in v.iter().enumerate() {
                    out[i * 4..i * 4 + 4].copy_from_slice(&x.to_be_bytes());
                }
            }
        }
    }

    /// Reads a value of type `t` from `b` (exactly its size).
    pub fn read(t: ValueType, b: &[u8]) -> Value {
        let f = |i: usize| f64::from_be_bytes(b[i * 8..i * 8 + 8].try_into().expect("8 bytes"));
        let u4 = |i: usize| u32::from_be_bytes(b[i * 4..i * 4 + 4].try_into().expect("4 bytes"));
        match t {
            ValueType::Bool => Value::Bool(b[0] != 0),
            ValueType::Uint8 => Value::U8(b[0]),
            ValueType::Uint32 => Value::U32(u4(0)),
            ValueType::Uint64 => Value::U64(u64::from_be_bytes(b[..8].try_into().expect("8"))),
            ValueType::Int32 => Value::I32(u4(0) as i32),
            ValueType::Double => Value::F64(f(0)),
            ValueType::Vector3d => Value::V3(core::array::from_fn(f)),
            ValueType::Vector6d => Value::V6(core::array::from_fn(f)),
            ValueType::Vector6Int32 => Value::V6I32(core::array::from_fn(|i| u4(i) as i32)),
            ValueType::Vector6Uint32 => Value::V6U32(core::array::from_fn(u4)),
        }
    }
}

/// Why a recipe or a data package does not fit together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecipeError {
    /// More fields than [`MAX_FIELDS`].
    TooManyFields,
    /// A type name that is not an RTDE type (the controller said `NOT_FOUND` or `IN_USE` at
    /// field `index`).
    Refused {
        /// Index of the field.
        index: usize,
    },
    /// A data package of the wrong length for the recipe.
    WrongLength {
        /// Bytes expected.
        expected: usize,
        /// Bytes received.
        got: usize,
    },
    /// A data package of another recipe.
    WrongRecipe {
        /// This recipe's id.
        expected: u8,
        /// The package's.
        got: u8,
    },
    /// The package codec failed.
    Codec(CodecError),
}

impl core::fmt::Display for RecipeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            RecipeError::TooManyFields => write!(f, "more than {MAX_FIELDS} fields in a recipe"),
            RecipeError::Refused { index } => {
                write!(
                    f,
                    "the controller refused field {index} (NOT_FOUND or IN_USE)"
                )
            }
            RecipeError::WrongLength { expected, got } => {
                write!(
                    f,
                    "data package of {got} bytes, the recipe needs {expected}"
                )
            }
            RecipeError::WrongRecipe { expected, got } => {
                write!(f, "data package of recipe {got}, expected {expected}")
            }
            RecipeError::Codec(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RecipeError {}

/// A recipe: id, types and byte offsets of its fields.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recipe {
    /// Recipe id.
    pub id: u8,
    types: [ValueType; MAX_FIELDS],
    offsets: [u16; MAX_FIELDS],
    count: usize,
    size: usize,
}

impl Recipe {
    /// A recipe from its id and types.
    pub fn new(id: u8, types: &[ValueType]) -> Result<Recipe, RecipeError> {
        if types.len() > MAX_FIELDS {
            return Err(RecipeError::TooManyFields);
        }
        let mut r = Recipe {
            id,
            types: [ValueType::Bool; MAX_FIELDS],
            offsets: [0; MAX_FIELDS],
            count: types.len(),
            size: 0,
        };
        for (i, &t) in types.iter().enumerate() {
            r.types[i] = t;
            r.offsets[i] = r.size as u16;
            r.size += t.size();
        }
        Ok(r)
    }

    /// A recipe from a setup reply's comma-separated types.
    pub fn from_reply(id: u8, types: &[u8]) -> Result<Recipe, RecipeError> {
        let mut buf = [ValueType::Bool; MAX_FIELDS];
        let mut n = 0;
        for (index, name) in types.split(|&b| b == b',').enumerate() {
            if name.is_empty() {
                continue;
            }
            let t = core::str::from_utf8(name)
                .ok()
                .and_then(ValueType::parse)
                .ok_or(RecipeError::Refused { index })?;
            if n == MAX_FIELDS {
                return Err(RecipeError::TooManyFields);
            }
            buf[n] = t;
            n += 1;
        }
        Recipe::new(id, &buf[..n])
    }

    /// Number of fields.
    pub fn len(&self) -> usize {
        self.count
    }

    /// `true` with no fields.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Bytes of the values.
    pub fn payload_size(&self) -> usize {
        self.size
    }

    /// Type of field `i`.
    pub fn field_type(&self, i: usize) -> Option<ValueType> {
        (i < self.count).then(|| self.types[i])
    }

    /// Checks that a data package belongs to this recipe.
    pub fn check(&self, recipe: u8, payload: &[u8]) -> Result<(), RecipeError> {
        if recipe != self.id {
            return Err(RecipeError::WrongRecipe {
                expected: self.id,
                got: recipe,
            });
        }
        if payload.len() != self.size {
            return Err(RecipeError::WrongLength {
                expected: self.size,
                got: payload.len(),
            });
        }
        Ok(())
    }

    /// Field `i` of a checked payload.
    pub fn get(&self, payload: &[u8], i: usize) -> Option<Value> {
        let t = self.field_type(i)?;
        let o = self.offsets[i] as usize;
        payload.get(o..o + t.size()).map(|b| Value::read(t, b))
    }

    /// Writes field `i` into a payload buffer; `false` when the value's type does not match.
    pub fn set(&self, payload: &mut [u8], i: usize, v: &Value) -> bool {
        let Some(t) = self.field_type(i) else {
            return false;
        };
        if v.value_type() != t {
            return false;
        }
        let o = self.offsets[i] as usize;
        match payload.get_mut(o..o + t.size()) {
            Some(out) => {
                v.write(out);
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_through_a_recipe() {
        let r = Recipe::from_reply(
            3,
            b"DOUBLE,VECTOR6D,INT32,UINT32,BOOL,UINT8,UINT64,VECTOR3D,VECTOR6INT32,VECTOR6UINT32,",
        )
        .unwrap();
        assert_eq!(r.len(), 10);
        let vals = [
            Value::F64(1.25),
            Value::V6([1.0, -2.0, 3.0, -4.0, 5.0, -6.0]),
            Value::I32(-7),
            Value::U32(9),
            Value::Bool(true),
            Value::U8(200),
            Value::U64(u64::MAX - 1),
            Value::V3([0.1, 0.2, 0.3]),
            Value::V6I32([-1, 2, -3, 4, -5, 6]),
            Value::V6U32([1, 2, 3, 4, 5, 6]),
        ];
        let mut payload = vec![0u8; r.payload_size()];
        for (i, v) in vals.iter().enumerate() {
            assert!(r.set(&mut payload, i, v));
        }
        assert!(!r.set(&mut payload, 0, &Value::I32(1)), "type checked");
        r.check(3, &payload).unwrap();
        for (i, v) in vals.iter().enumerate() {
            assert_eq!(r.get(&payload, i), Some(*v));
        }
        assert_eq!(
            r.check(4, &payload),
            Err(RecipeError::WrongRecipe {
                expected: 3,
                got: 4
            })
        );
        assert!(matches!(
            r.check(3, &payload[1..]),
            Err(RecipeError::WrongLength { .. })
        ));
        assert_eq!(
            Recipe::from_reply(1, b"DOUBLE,NOT_FOUND"),
            Err(RecipeError::Refused { index: 1 })
        );
    }
}
