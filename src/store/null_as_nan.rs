//! Reading a stored result.json whose non-finite numbers were written as `null`.
//!
//! serde_json writes NaN and ±∞ as `null` and refuses to read `null` back into an `f64`, so a run
//! that ended "done" with a NaN mean (a pass too short for a steady part, say) would be stored but
//! never read again: its job, its plots and every comparison holding it would fail. Here a JSON
//! value is read through a [`Deserializer`] that hands NaN to a visitor asking for an `f64` (or
//! `f32`) where the JSON holds `null`, and is otherwise serde_json's own: an `Option` still reads
//! `null` as `None`, a missing field or a wrong type is still an error. Inside an enum's payload
//! values are read as serde_json reads them (no result field is an enum holding a number).

use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, Visitor};
use serde::forward_to_deserialize_any;
use serde_json::{Map, Value};

/// `T` from JSON text, reading `null` as NaN where a float is expected.
pub(crate) fn from_str<T: DeserializeOwned>(json: &str) -> Result<T, serde_json::Error> {
    let value: Value = serde_json::from_str(json)?;
    T::deserialize(NullAsNan(value))
}

/// A JSON value that reads `null` as NaN for a float.
struct NullAsNan(Value);

impl<'de> de::Deserializer<'de> for NullAsNan {
    type Error = serde_json::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Array(items) => visitor.visit_seq(Seq(items.into_iter())),
            Value::Object(map) => visitor.visit_map(Entries {
                iter: map.into_iter(),
                value: None,
            }),
            other => other.deserialize_any(visitor),
        }
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_f64(f64::NAN),
            other => other.deserialize_f64(visitor),
        }
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_f32(f32::NAN),
            other => other.deserialize_f32(visitor),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            other => visitor.visit_some(NullAsNan(other)),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0.deserialize_enum(name, variants, visitor)
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 char str string bytes byte_buf unit
        unit_struct seq tuple tuple_struct map struct identifier ignored_any
    }
}

/// The elements of an array, each read as [`NullAsNan`].
struct Seq(std::vec::IntoIter<Value>);

impl<'de> de::SeqAccess<'de> for Seq {
    type Error = serde_json::Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Self::Error> {
        self.0
            .next()
            .map(|v| seed.deserialize(NullAsNan(v)))
            .transpose()
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.0.len())
    }
}

/// The entries of an object: keys as serde_json reads them, values as [`NullAsNan`].
struct Entries {
    iter: <Map<String, Value> as IntoIterator>::IntoIter,
    value: Option<Value>,
}

impl<'de> de::MapAccess<'de> for Entries {
    type Error = serde_json::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        match self.iter.next() {
            Some((k, v)) => {
                self.value = Some(v);
                seed.deserialize(k.into_deserializer()).map(Some)
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, Self::Error> {
        let v = self
            .value
            .take()
            .ok_or_else(|| de::Error::custom("a value was asked for before its key"))?;
        seed.deserialize(NullAsNan(v))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.iter.len())
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::*;

    #[derive(Debug, Deserialize, PartialEq)]
    struct Inner {
        mean: f64,
        points: Vec<[f64; 2]>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        name: String,
        count: u32,
        optional: Option<f64>,
        inner: Inner,
    }

    #[test]
    fn null_reads_as_nan_for_a_float_and_as_none_for_an_option() {
        let o: Outer = from_str(
            r#"{"name": "a", "count": 3, "optional": null,
                "inner": {"mean": null, "points": [[1, null], [2.5, 3]]}}"#,
        )
        .unwrap();
        assert_eq!((o.name.as_str(), o.count, o.optional), ("a", 3, None));
        assert!(o.inner.mean.is_nan());
        assert_eq!(o.inner.points[0][0], 1.0);
        assert!(o.inner.points[0][1].is_nan());
        assert_eq!(o.inner.points[1], [2.5, 3.0]);
        let o: Outer = from_str(
            r#"{"name": "a", "count": 3, "optional": 2, "inner": {"mean": 1, "points": []}}"#,
        )
        .unwrap();
        assert_eq!((o.optional, o.inner.mean), (Some(2.0), 1.0));
    }

    #[test]
    fn a_missing_field_an_unknown_key_or_a_wrong_type_is_still_refused() {
        let missing = r#"{"name": "a", "count": 3, "optional": null, "inner": {"points": []}}"#;
        assert!(from_str::<Outer>(missing)
            .unwrap_err()
            .to_string()
            .contains("mean"));
        let unknown = r#"{"name": "a", "count": 3, "optional": null, "colour": 1,
                          "inner": {"mean": 1, "points": []}}"#;
        assert!(from_str::<Outer>(unknown)
            .unwrap_err()
            .to_string()
            .contains("colour"));
        let wrong = r#"{"name": null, "count": 3, "optional": null,
                        "inner": {"mean": 1, "points": []}}"#;
        assert!(from_str::<Outer>(wrong).is_err());
        assert!(from_str::<Outer>("{").is_err());
    }
}
