//! Self-description of the wire types: a JSON Schema per type (for MCAP/Foxglove and for humans),
//! and from it a **layout id** that goes into every iceoryx2 type name and the record log header.
//!
//! Why a layout id: iceoryx2 refuses to connect ports whose payload type names, sizes or
//! alignments differ. Two builds whose `ArmState` has the same size but swapped fields would still
//! connect and silently misread each other. The layout id hashes the field names, order and types
//! (recursively) plus size and alignment, so such builds get `IncompatibleTypes` instead.

use serde_json::{Value, json};

/// A type that can describe itself as JSON Schema (draft 2020-12 subset).
///
/// Object schemas list `properties` in declaration order (serde_json's `preserve_order`), which
/// the layout id depends on.
pub trait JsonSchema {
    /// The schema of this type.
    fn json_schema() -> Value;
}

macro_rules! schema_prim {
    ($($t:ty => $kind:literal),* $(,)?) => { $(
        impl JsonSchema for $t {
            fn json_schema() -> Value {
                json!({ "type": $kind, "format": stringify!($t) })
            }
        }
    )* };
}
schema_prim!(
    u8 => "integer", u16 => "integer", u32 => "integer", u64 => "integer",
    i8 => "integer", i16 => "integer", i32 => "integer", i64 => "integer",
    f32 => "number", f64 => "number",
);

impl<T: JsonSchema, const N: usize> JsonSchema for [T; N] {
    fn json_schema() -> Value {
        json!({ "type": "array", "items": T::json_schema(), "minItems": N, "maxItems": N })
    }
}

impl<T: JsonSchema + Copy, const N: usize> JsonSchema for rt_core::FixedVec<T, N> {
    fn json_schema() -> Value {
        json!({ "type": "array", "items": T::json_schema(), "maxItems": N })
    }
}

/// Builds an object schema from `(field name, field schema)` pairs, in order. Fields named `pad`
/// (explicit padding, `#[serde(skip)]` in every wire type) are left out.
pub fn object_schema(title: &str, fields: &[(&str, Value)]) -> Value {
    let fields: Vec<&(&str, Value)> = fields.iter().filter(|(n, _)| *n != "pad").collect();
    let mut props = serde_json::Map::new();
    for (name, schema) in &fields {
        props.insert((*name).to_owned(), schema.clone());
    }
    let required: Vec<&str> = fields.iter().map(|(n, _)| *n).collect();
    json!({
        "title": title,
        "type": "object",
        "properties": Value::Object(props),
        "required": required,
        "additionalProperties": false,
    })
}

/// Schemas of rt-core's plain types, written out here because rt-core knows nothing of the bus.
/// `tests::rt_core_schemas_match_their_serde_form` keeps these lists equal to the real fields.
macro_rules! schema_for_foreign {
    ($ty:path, $title:literal { $($field:ident : $fty:ty),* $(,)? }) => {
        impl JsonSchema for $ty {
            fn json_schema() -> Value {
                object_schema($title, &[$((stringify!($field), <$fty as JsonSchema>::json_schema())),*])
            }
        }
    };
}

use rt_core::capacity::{MAX_KEY_POINTS, MAX_SEGMENTS};
schema_for_foreign!(rt_core::Vec2, "Vec2" { x: f64, y: f64 });
schema_for_foreign!(rt_core::Pose2, "Pose2" { x: f64, y: f64, yaw: f64 });
schema_for_foreign!(rt_core::Segment, "Segment" {
    a: rt_core::Vec2, b: rt_core::Vec2,
    affordance_left: rt_core::Vec2, affordance_right: rt_core::Vec2,
});
schema_for_foreign!(rt_core::KeyPoint, "KeyPoint" {
    point: rt_core::Vec2, manoeuvrability: f64, segment: u8, side: u8,
});
schema_for_foreign!(rt_core::ToolModel, "ToolModel" {
    segments: rt_core::FixedVec<rt_core::Segment, MAX_SEGMENTS>,
    key_points: rt_core::FixedVec<rt_core::KeyPoint, MAX_KEY_POINTS>,
    grasp: rt_core::Vec2, width: f64, length: f64, block_radius: f64, tip_segment: u8,
});

/// 64-bit FNV-1a: small, stable across Rust versions and platforms (unlike `DefaultHasher`).
pub const fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    h
}

/// The layout id of `T`: hash of its JSON Schema, size and alignment.
pub fn layout_id<T: JsonSchema>() -> u64 {
    let text = format!(
        "{}|size={}|align={}",
        T::json_schema(),
        core::mem::size_of::<T>(),
        core::mem::align_of::<T>()
    );
    fnv1a64(text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys serde writes must be exactly the schema's properties, in the same order: a field
    /// added to an rt-core type without its schema here fails this test.
    fn keys_match<T: JsonSchema + serde::Serialize + Default>() {
        let value = serde_json::to_value(T::default()).unwrap();
        let keys: Vec<&String> = value.as_object().unwrap().keys().collect();
        let schema = T::json_schema();
        let props: Vec<&String> = schema["properties"].as_object().unwrap().keys().collect();
        assert_eq!(keys, props, "{}", core::any::type_name::<T>());
    }

    #[test]
    fn rt_core_schemas_match_their_serde_form() {
        keys_match::<rt_core::Vec2>();
        keys_match::<rt_core::Pose2>();
        keys_match::<rt_core::Segment>();
        keys_match::<rt_core::KeyPoint>();
        keys_match::<rt_core::ToolModel>();
    }

    #[test]
    fn message_schemas_match_their_serde_form() {
        use crate::wire::*;
        keys_match::<ArmState>();
        keys_match::<Scene>();
        keys_match::<TrackedPose>();
        keys_match::<SceneTool>();
        keys_match::<WallPolyline>();
        keys_match::<ToolModelMsg>();
        keys_match::<PlanStep>();
        keys_match::<Subtask>();
        keys_match::<SubtaskStatus>();
        keys_match::<Plan>();
        keys_match::<LoopStats>();
        keys_match::<PlanRequest>();
        keys_match::<PlanReply>();
        keys_match::<FrameHeader>();
    }

    #[test]
    fn layout_id_sees_order_and_type() {
        struct A;
        struct B;
        impl JsonSchema for A {
            fn json_schema() -> Value {
                object_schema("X", &[("a", f64::json_schema()), ("b", u64::json_schema())])
            }
        }
        impl JsonSchema for B {
            fn json_schema() -> Value {
                object_schema("X", &[("b", u64::json_schema()), ("a", f64::json_schema())])
            }
        }
        assert_ne!(layout_id::<A>(), layout_id::<B>());
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    }
}
