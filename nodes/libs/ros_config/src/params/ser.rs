//! A serde `Serializer` that writes a configuration struct as ROS 2 parameters: the inverse of
//! `de.rs`. Nested groups become dotted names, lists become typed arrays, `None` is left out
//! (the deserializer reads a missing key as `None`), and every value without a ROS 2 parameter
//! type is an error that names its parameter.

use std::fmt;

use serde::ser::{self, Serialize};

use super::ParamValue;
use crate::error::{Error, Result};

/// The parameters of `config` as the group `prefix`: every leaf as `prefix.key.subkey`, in name
/// order (each group's keys sorted, so the parameters do not depend on the struct's field
/// order). Numbers keep their type (a float is a double, an integer an integer), a list must be
/// non-empty and of one type, unit enum variants are strings and other variants a group of one
/// key, as [`super::NodeParams::deserialize`] reads them.
pub fn to_params(prefix: &str, config: &impl Serialize) -> Result<Vec<(String, ParamValue)>> {
    let value = config
        .serialize(ValueSerializer)
        .map_err(|e| Error::Config(format!("the {prefix} configuration: {e}")))?;
    if !matches!(value, Value::Group(_)) {
        return Err(Error::Config(format!(
            "the {prefix} configuration is not a group of parameters"
        )));
    }
    let mut params = Vec::new();
    flatten_into(prefix, value, &mut params)?;
    Ok(params)
}

/// What a serialised value is before it is named.
enum Value {
    /// A bool, integer, double or string.
    Scalar(ParamValue),
    /// A sequence, typed once its items are known.
    List(Vec<Value>),
    /// A struct, map or non-unit enum variant: keys and values.
    Group(Vec<(String, Value)>),
    /// `None`: no parameter.
    Absent,
    /// A value no parameter can hold, and why.
    Untyped(&'static str),
}

/// The leaves of `value` as parameters named from `name`, nested keys joined by dots.
fn flatten_into(name: &str, value: Value, params: &mut Vec<(String, ParamValue)>) -> Result<()> {
    let untyped = |why: &str| {
        Error::Config(format!(
            "parameter {name} has no ROS 2 parameter type: {why}"
        ))
    };
    match value {
        Value::Group(mut entries) => {
            entries.sort_by(|(a, _), (b, _)| a.cmp(b));
            for (key, value) in entries {
                flatten_into(&format!("{name}.{key}"), value, params)?;
            }
        }
        Value::Scalar(value) => params.push((name.to_owned(), value)),
        Value::List(items) => {
            let array = array_param(items).ok_or_else(|| {
                untyped("a list must be non-empty and hold bools, integers, doubles or strings, all of one type")
            })?;
            params.push((name.to_owned(), array));
        }
        Value::Absent => {}
        Value::Untyped(why) => return Err(untyped(why)),
    }
    Ok(())
}

/// A list as a ROS 2 array parameter: non-empty, every item a scalar of one type.
fn array_param(items: Vec<Value>) -> Option<ParamValue> {
    fn all<T>(items: &[Value], one: impl Fn(&ParamValue) -> Option<T>) -> Option<Vec<T>> {
        items
            .iter()
            .map(|item| match item {
                Value::Scalar(value) => one(value),
                _ => None,
            })
            .collect()
    }
    if items.is_empty() {
        return None;
    }
    use ParamValue::*;
    let double = |v: &ParamValue| if let Double(x) = v { Some(*x) } else { None };
    let integer = |v: &ParamValue| if let Integer(x) = v { Some(*x) } else { None };
    let bool = |v: &ParamValue| if let Bool(x) = v { Some(*x) } else { None };
    let string = |v: &ParamValue| {
        if let String(x) = v {
            Some(x.clone())
        } else {
            None
        }
    };
    all(&items, double)
        .map(DoubleArray)
        .or_else(|| all(&items, integer).map(IntegerArray))
        .or_else(|| all(&items, bool).map(BoolArray))
        .or_else(|| all(&items, string).map(StringArray))
}

/// An error of the value's own `Serialize` (or a map key that is no name).
#[derive(Debug)]
struct SerError(String);

impl fmt::Display for SerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SerError {}

impl ser::Error for SerError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        SerError(msg.to_string())
    }
}

type SerResult<T> = std::result::Result<T, SerError>;

/// Serialises one value into a [`Value`].
struct ValueSerializer;

impl ValueSerializer {
    fn integer(value: impl TryInto<i64>) -> Value {
        value
            .try_into()
            .map_or(Value::Untyped("an integer beyond the 64-bit range"), |v| {
                Value::Scalar(ParamValue::Integer(v))
            })
    }
}

/// A group of one key, how an enum variant with data is written.
fn variant(name: &'static str, value: Value) -> Value {
    Value::Group(vec![(name.to_owned(), value)])
}

/// The `Serializer` methods of the integer types: [`ValueSerializer::integer`].
macro_rules! integers {
    ($($method:ident: $ty:ty),*) => {$(
        fn $method(self, v: $ty) -> SerResult<Value> {
            Ok(Self::integer(v))
        }
    )*};
}

impl ser::Serializer for ValueSerializer {
    type Ok = Value;
    type Error = SerError;
    type SerializeSeq = ListSerializer;
    type SerializeTuple = ListSerializer;
    type SerializeTupleStruct = ListSerializer;
    type SerializeTupleVariant = ListSerializer;
    type SerializeMap = GroupSerializer;
    type SerializeStruct = GroupSerializer;
    type SerializeStructVariant = GroupSerializer;

    fn serialize_bool(self, v: bool) -> SerResult<Value> {
        Ok(Value::Scalar(ParamValue::Bool(v)))
    }
    integers!(
        serialize_i8: i8,
        serialize_i16: i16,
        serialize_i32: i32,
        serialize_i64: i64,
        serialize_i128: i128,
        serialize_u8: u8,
        serialize_u16: u16,
        serialize_u32: u32,
        serialize_u64: u64,
        serialize_u128: u128
    );
    fn serialize_f32(self, v: f32) -> SerResult<Value> {
        self.serialize_f64(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> SerResult<Value> {
        Ok(if v.is_subnormal() {
            Value::Untyped("a subnormal double, which rcl's parser refuses (a range error)")
        } else {
            Value::Scalar(ParamValue::Double(v))
        })
    }
    fn serialize_char(self, v: char) -> SerResult<Value> {
        self.serialize_str(v.encode_utf8(&mut [0; 4]))
    }
    fn serialize_str(self, v: &str) -> SerResult<Value> {
        Ok(Value::Scalar(ParamValue::String(v.to_owned())))
    }
    fn serialize_bytes(self, v: &[u8]) -> SerResult<Value> {
        Ok(Value::List(v.iter().map(|&b| Self::integer(b)).collect()))
    }
    fn serialize_none(self) -> SerResult<Value> {
        Ok(Value::Absent)
    }
    fn serialize_some<T: ?Sized + Serialize>(self, value: &T) -> SerResult<Value> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> SerResult<Value> {
        Ok(Value::Untyped("a unit value"))
    }
    fn serialize_unit_struct(self, _name: &'static str) -> SerResult<Value> {
        self.serialize_unit()
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> SerResult<Value> {
        self.serialize_str(variant)
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _name: &'static str,
        value: &T,
    ) -> SerResult<Value> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _name: &'static str,
        _index: u32,
        name: &'static str,
        value: &T,
    ) -> SerResult<Value> {
        Ok(variant(name, value.serialize(self)?))
    }
    fn serialize_seq(self, len: Option<usize>) -> SerResult<ListSerializer> {
        Ok(ListSerializer {
            items: Vec::with_capacity(len.unwrap_or(0)),
            variant: None,
        })
    }
    fn serialize_tuple(self, len: usize) -> SerResult<ListSerializer> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _name: &'static str, len: usize) -> SerResult<ListSerializer> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        name: &'static str,
        len: usize,
    ) -> SerResult<ListSerializer> {
        Ok(ListSerializer {
            variant: Some(name),
            ..self.serialize_seq(Some(len))?
        })
    }
    fn serialize_map(self, len: Option<usize>) -> SerResult<GroupSerializer> {
        Ok(GroupSerializer {
            entries: Vec::with_capacity(len.unwrap_or(0)),
            key: None,
            variant: None,
        })
    }
    fn serialize_struct(self, _name: &'static str, len: usize) -> SerResult<GroupSerializer> {
        self.serialize_map(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        name: &'static str,
        len: usize,
    ) -> SerResult<GroupSerializer> {
        Ok(GroupSerializer {
            variant: Some(name),
            ..self.serialize_map(Some(len))?
        })
    }
}

/// The items of a sequence, tuple or tuple variant (`variant`: its name).
struct ListSerializer {
    items: Vec<Value>,
    variant: Option<&'static str>,
}

impl ListSerializer {
    fn push<T: ?Sized + Serialize>(&mut self, value: &T) -> SerResult<()> {
        self.items.push(value.serialize(ValueSerializer)?);
        Ok(())
    }

    fn finish(self) -> SerResult<Value> {
        let list = Value::List(self.items);
        Ok(match self.variant {
            Some(name) => variant(name, list),
            None => list,
        })
    }
}

/// The sequence-like compound traits, each [`ListSerializer::push`] then
/// [`ListSerializer::finish`].
macro_rules! list_compounds {
    ($($trait:ident::$method:ident),*) => {$(
        impl ser::$trait for ListSerializer {
            type Ok = Value;
            type Error = SerError;
            fn $method<T: ?Sized + Serialize>(&mut self, value: &T) -> SerResult<()> {
                self.push(value)
            }
            fn end(self) -> SerResult<Value> {
                self.finish()
            }
        }
    )*};
}

list_compounds!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

/// The entries of a struct, map or struct variant (`variant`: its name); `key` waits for its
/// value.
struct GroupSerializer {
    entries: Vec<(String, Value)>,
    key: Option<String>,
    variant: Option<&'static str>,
}

impl GroupSerializer {
    fn insert<T: ?Sized + Serialize>(&mut self, key: String, value: &T) -> SerResult<()> {
        self.entries.push((key, value.serialize(ValueSerializer)?));
        Ok(())
    }

    fn finish(self) -> SerResult<Value> {
        let group = Value::Group(self.entries);
        Ok(match self.variant {
            Some(name) => variant(name, group),
            None => group,
        })
    }
}

impl ser::SerializeMap for GroupSerializer {
    type Ok = Value;
    type Error = SerError;
    fn serialize_key<T: ?Sized + Serialize>(&mut self, key: &T) -> SerResult<()> {
        match key.serialize(ValueSerializer)? {
            Value::Scalar(ParamValue::String(name)) => self.key = Some(name),
            Value::Scalar(ParamValue::Integer(number)) => self.key = Some(number.to_string()),
            _ => {
                return Err(SerError(
                    "a map key must be a string or an integer to name a parameter".to_owned(),
                ));
            }
        }
        Ok(())
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, value: &T) -> SerResult<()> {
        let key = self
            .key
            .take()
            .ok_or_else(|| SerError("a map value without its key".to_owned()))?;
        self.insert(key, value)
    }
    fn end(self) -> SerResult<Value> {
        self.finish()
    }
}

/// The struct-like compound traits, each [`GroupSerializer::insert`] per field then
/// [`GroupSerializer::finish`].
macro_rules! struct_compounds {
    ($($trait:ident),*) => {$(
        impl ser::$trait for GroupSerializer {
            type Ok = Value;
            type Error = SerError;
            fn serialize_field<T: ?Sized + Serialize>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> SerResult<()> {
                self.insert(key.to_owned(), value)
            }
            fn end(self) -> SerResult<Value> {
                self.finish()
            }
        }
    )*};
}

struct_compounds!(SerializeStruct, SerializeStructVariant);

#[cfg(test)]
mod tests {
    use serde::Serialize;

    use super::*;

    #[derive(Serialize)]
    struct Zones {
        edges: Vec<f64>,
    }

    #[derive(Serialize)]
    #[serde(rename_all = "snake_case")]
    enum Mode {
        Absolute,
        Fixed { speed: f64 },
    }

    #[derive(Serialize)]
    struct Config {
        options: usize,
        epsilon: f64,
        mode: Mode,
        hold: Mode,
        on: bool,
        zones: Zones,
        names: Vec<String>,
        camera: Option<String>,
    }

    fn config() -> Config {
        Config {
            options: 2,
            epsilon: 0.5,
            mode: Mode::Absolute,
            hold: Mode::Fixed { speed: 1.5 },
            on: false,
            zones: Zones {
                edges: vec![1.4, 2.0],
            },
            names: vec!["a".into()],
            camera: None,
        }
    }

    #[test]
    fn a_configuration_becomes_its_typed_parameters_in_name_order() {
        let params = to_params("hireps", &config()).unwrap();
        let expected = [
            ("hireps.epsilon", ParamValue::Double(0.5)),
            ("hireps.hold.fixed.speed", ParamValue::Double(1.5)),
            ("hireps.mode", ParamValue::String("absolute".into())),
            ("hireps.names", ParamValue::StringArray(vec!["a".into()])),
            ("hireps.on", ParamValue::Bool(false)),
            ("hireps.options", ParamValue::Integer(2)),
            (
                "hireps.zones.edges",
                ParamValue::DoubleArray(vec![1.4, 2.0]),
            ),
        ];
        let expected: Vec<(String, ParamValue)> = expected
            .into_iter()
            .map(|(name, value)| (name.to_owned(), value))
            .collect();
        assert_eq!(params, expected);
    }

    #[test]
    fn values_without_a_parameter_type_name_their_parameter() {
        fn error(config: &impl Serialize) -> String {
            to_params("model", config).unwrap_err().to_string()
        }
        let empty = Zones { edges: vec![] };
        assert_eq!(
            error(&empty),
            "parameter model.edges has no ROS 2 parameter type: a list must be non-empty and \
             hold bools, integers, doubles or strings, all of one type"
        );
        let subnormal = Zones {
            edges: vec![f64::MIN_POSITIVE / 2.0],
        };
        assert!(error(&subnormal).contains("model.edges"));
        #[derive(Serialize)]
        struct Gain {
            gain: f64,
        }
        assert!(error(&Gain { gain: -1e-310 }).starts_with("parameter model.gain"));
        #[derive(Serialize)]
        struct Nested {
            rows: Vec<Vec<f64>>,
        }
        let nested = Nested {
            rows: vec![vec![1.0]],
        };
        assert!(error(&nested).starts_with("parameter model.rows has no ROS 2 parameter type"));
        #[derive(Serialize)]
        struct Huge {
            count: u64,
        }
        assert!(error(&Huge { count: u64::MAX }).contains("beyond the 64-bit range"));
        assert_eq!(
            error(&3.0),
            "the model configuration is not a group of parameters"
        );
    }
}
