//! A serde `Deserializer` over [`NodeParams`]: dotted names become nested groups, every struct
//! rejects keys it does not have, and every error names the key and where its value came from.

use std::collections::BTreeMap;
use std::fmt;

use serde::de::{
    self, DeserializeOwned, DeserializeSeed, EnumAccess, Expected, IntoDeserializer, MapAccess,
    SeqAccess, Unexpected, VariantAccess, Visitor,
};

use super::{NodeParams, Origin, ParamValue};
use crate::error::{Error, Result};

/// The deserializer's error: raw messages are located (prefixed with the key and origin) by the
/// group or list that handed out the value.
#[derive(Debug)]
pub(super) enum DeError {
    /// A message that does not say yet which parameter it is about.
    Custom(String),
    /// A struct field with no parameter, located by the group that owns the struct.
    Missing(&'static str),
    /// A complete message.
    Done(String),
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DeError::Custom(m) | DeError::Done(m) => f.write_str(m),
            DeError::Missing(field) => write!(f, "missing parameter '{field}'"),
        }
    }
}

impl std::error::Error for DeError {}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        DeError::Custom(msg.to_string())
    }

    fn invalid_type(unexp: Unexpected<'_>, exp: &dyn Expected) -> Self {
        let found = match unexp {
            Unexpected::Map => "a group of parameters".to_owned(),
            Unexpected::Seq => "a list".to_owned(),
            other => other.to_string(),
        };
        let expected = exp.to_string();
        let scalar = matches!(
            unexp,
            Unexpected::Bool(_) | Unexpected::Signed(_) | Unexpected::Float(_)
        );
        let hint = if scalar && expected.contains("string") {
            " (quote it to make it a string)"
        } else {
            ""
        };
        DeError::Custom(format!("expected {expected}, found {found}{hint}"))
    }

    fn missing_field(field: &'static str) -> Self {
        DeError::Missing(field)
    }
}

type DeResult<T> = std::result::Result<T, DeError>;

/// The dotted names as a tree.
enum Tree<'t> {
    /// Full name, value, origin.
    Leaf(&'t str, &'t ParamValue, &'t Origin),
    /// The group's prefix (`arm.`) and its children.
    Group(String, BTreeMap<&'t str, Tree<'t>>),
}

/// The node and the files, for messages about missing parameters.
struct Ctx<'t> {
    node: &'t str,
    files: &'t [String],
}

fn conflict(name: &str, origin: &Origin, other: &str, other_origin: &Origin) -> Error {
    Error::Config(format!(
        "{origin}: parameter '{name}' and parameter '{other}' ({other_origin}) clash: a name \
         cannot be both a value and a group of parameters"
    ))
}

fn build_tree(params: &NodeParams) -> Result<BTreeMap<&str, Tree<'_>>> {
    let mut root: BTreeMap<&str, Tree> = BTreeMap::new();
    for (name, (value, origin)) in &params.values {
        let parts: Vec<&str> = name.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(Error::Config(format!(
                "{origin}: parameter name '{name}' has an empty part between dots"
            )));
        }
        let Some((last, groups)) = parts.split_last() else {
            continue;
        };
        let mut map = &mut root;
        for (i, part) in groups.iter().enumerate() {
            let prefix = format!("{}.", parts[..=i].join("."));
            match map
                .entry(part)
                .or_insert_with(|| Tree::Group(prefix, BTreeMap::new()))
            {
                Tree::Group(_, children) => map = children,
                Tree::Leaf(other, _, other_origin) => {
                    return Err(conflict(name, origin, other, other_origin));
                }
            }
        }
        match map.get(last) {
            Some(Tree::Group(_, children)) => {
                let (other, other_origin) = first_leaf(children).unwrap_or((name, origin));
                return Err(conflict(name, origin, other, other_origin));
            }
            Some(Tree::Leaf(..)) | None => {
                map.insert(last, Tree::Leaf(name, value, origin));
            }
        }
    }
    Ok(root)
}

/// The first parameter in a group, to point at the group in messages.
fn first_leaf<'t>(mut map: &'t BTreeMap<&'t str, Tree<'t>>) -> Option<(&'t str, &'t Origin)> {
    loop {
        match map.values().next()? {
            Tree::Leaf(name, _, origin) => return Some((name, origin)),
            Tree::Group(_, children) => map = children,
        }
    }
}

fn locate_leaf(e: DeError, key: &str, origin: &Origin) -> DeError {
    match e {
        DeError::Custom(m) => DeError::Done(format!("{origin}: parameter '{key}': {m}")),
        DeError::Missing(field) => {
            DeError::Done(format!("{origin}: parameter '{key}': missing '{field}'"))
        }
        done @ DeError::Done(_) => done,
    }
}

fn locate_group(
    e: DeError,
    prefix: &str,
    children: &BTreeMap<&str, Tree<'_>>,
    ctx: &Ctx<'_>,
) -> DeError {
    match e {
        DeError::Missing(field) => {
            let key = format!("{prefix}{field}");
            let hint = if ctx.files.is_empty() {
                format!("no --params-file was given; pass one, or -p {key}:=VALUE")
            } else {
                format!(
                    "not set for this node in {}; add it under ros__parameters, or pass -p \
                     {key}:=VALUE",
                    ctx.files.join(", ")
                )
            };
            DeError::Done(format!("{}: missing parameter '{key}' ({hint})", ctx.node))
        }
        DeError::Custom(m) => match first_leaf(children) {
            Some((_, origin)) if !prefix.is_empty() => {
                DeError::Done(format!("{origin}: parameters '{prefix}*': {m}"))
            }
            _ => DeError::Done(format!("{}: {m}", ctx.node)),
        },
        done @ DeError::Done(_) => done,
    }
}

fn locate_child(e: DeError, child: &Tree<'_>, ctx: &Ctx<'_>) -> DeError {
    match child {
        Tree::Leaf(name, _, origin) => locate_leaf(e, name, origin),
        Tree::Group(prefix, children) => locate_group(e, prefix, children, ctx),
    }
}

pub(super) fn from_params<T: DeserializeOwned>(params: &NodeParams) -> Result<T> {
    let root = build_tree(params)?;
    let ctx = Ctx {
        node: &params.node,
        files: &params.files,
    };
    let group = GroupDe {
        prefix: "",
        children: &root,
        ctx: &ctx,
    };
    T::deserialize(group).map_err(|e| Error::Config(locate_group(e, "", &root, &ctx).to_string()))
}

/// One scalar or list value.
#[derive(Clone, Copy)]
enum Val<'t> {
    Bool(bool),
    Int(i64),
    Double(f64),
    Str(&'t str),
    List(&'t ParamValue),
}

impl<'t> Val<'t> {
    fn of(value: &'t ParamValue) -> Self {
        match value {
            ParamValue::Bool(v) => Val::Bool(*v),
            ParamValue::Integer(v) => Val::Int(*v),
            ParamValue::Double(v) => Val::Double(*v),
            ParamValue::String(v) => Val::Str(v),
            list => Val::List(list),
        }
    }

    fn unexpected(self) -> Unexpected<'t> {
        match self {
            Val::Bool(v) => Unexpected::Bool(v),
            Val::Int(v) => Unexpected::Signed(v),
            Val::Double(v) => Unexpected::Float(v),
            Val::Str(v) => Unexpected::Str(v),
            Val::List(_) => Unexpected::Seq,
        }
    }
}

fn list_len(list: &ParamValue) -> usize {
    match list {
        ParamValue::BoolArray(v) => v.len(),
        ParamValue::IntegerArray(v) => v.len(),
        ParamValue::DoubleArray(v) => v.len(),
        ParamValue::StringArray(v) => v.len(),
        _ => 0,
    }
}

fn list_item(list: &ParamValue, i: usize) -> Option<Val<'_>> {
    match list {
        ParamValue::BoolArray(v) => v.get(i).map(|x| Val::Bool(*x)),
        ParamValue::IntegerArray(v) => v.get(i).map(|x| Val::Int(*x)),
        ParamValue::DoubleArray(v) => v.get(i).map(|x| Val::Double(*x)),
        ParamValue::StringArray(v) => v.get(i).map(|x| Val::Str(x)),
        _ => None,
    }
}

/// Deserializes one value; its errors are located by whoever handed it out.
struct ValDe<'t> {
    name: &'t str,
    val: Val<'t>,
}

impl<'de, 't> de::Deserializer<'de> for ValDe<'t> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        match self.val {
            Val::Bool(v) => visitor.visit_bool(v),
            Val::Int(v) => visitor.visit_i64(v),
            Val::Double(v) => visitor.visit_f64(v),
            Val::Str(v) => visitor.visit_str(v),
            Val::List(list) => {
                let mut seq = SeqDe {
                    name: self.name,
                    list,
                    index: 0,
                };
                let value = visitor.visit_seq(&mut seq)?;
                let len = list_len(list);
                if seq.index < len {
                    return Err(DeError::Custom(format!(
                        "the list has {len} values, expected {}",
                        seq.index
                    )));
                }
                Ok(value)
            }
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        visitor.visit_some(self)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> DeResult<V::Value> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        _fields: &'static [&'static str],
        _visitor: V,
    ) -> DeResult<V::Value> {
        let expected = format!("a group of parameters {}.* ({name})", self.name);
        Err(de::Error::invalid_type(
            self.val.unexpected(),
            &expected.as_str(),
        ))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> DeResult<V::Value> {
        match self.val {
            Val::Str(v) => visitor.visit_enum(v.into_deserializer()),
            other => Err(de::Error::invalid_type(other.unexpected(), &visitor)),
        }
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct seq tuple tuple_struct map identifier
    }
}

/// The items of a list value.
struct SeqDe<'t> {
    name: &'t str,
    list: &'t ParamValue,
    index: usize,
}

impl<'de> SeqAccess<'de> for SeqDe<'_> {
    type Error = DeError;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> DeResult<Option<S::Value>> {
        let Some(val) = list_item(self.list, self.index) else {
            return Ok(None);
        };
        self.index += 1;
        // The caller locates the error with the list's name; add the index here.
        let index = self.index - 1;
        seed.deserialize(ValDe {
            name: self.name,
            val,
        })
        .map(Some)
        .map_err(|e| match e {
            DeError::Custom(m) => DeError::Custom(format!("item {index}: {m}")),
            other => other,
        })
    }

    fn size_hint(&self) -> Option<usize> {
        Some(list_len(self.list) - self.index)
    }
}

/// Deserializes a group of parameters (the root, or `arm.*`) as a struct or map.
struct GroupDe<'a, 't> {
    prefix: &'a str,
    children: &'a BTreeMap<&'t str, Tree<'t>>,
    ctx: &'a Ctx<'a>,
}

impl<'a, 't> GroupDe<'a, 't> {
    fn map(&self, skip: Option<&'static str>) -> MapDe<'a, 't> {
        MapDe {
            iter: self.children.iter(),
            pending: None,
            skip,
            ctx: self.ctx,
        }
    }

    fn locate(&self, e: DeError) -> DeError {
        locate_group(e, self.prefix, self.children, self.ctx)
    }
}

impl<'de> de::Deserializer<'de> for GroupDe<'_, '_> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        let result = visitor.visit_map(self.map(None));
        result.map_err(|e| self.locate(e))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> DeResult<V::Value> {
        let skip =
            (self.prefix.is_empty() && !fields.contains(&"use_sim_time")).then_some("use_sim_time");
        for (key, child) in self.children {
            if fields.contains(key) || skip == Some(*key) {
                continue;
            }
            let (name, origin) = match child {
                Tree::Leaf(name, _, origin) => (*name, *origin),
                Tree::Group(_, children) => match first_leaf(children) {
                    Some(leaf) => leaf,
                    None => continue,
                },
            };
            let expected = if fields.is_empty() {
                "this group takes no parameters".to_owned()
            } else {
                format!("expected one of: {}", fields.join(", "))
            };
            return Err(DeError::Done(format!(
                "{origin}: unknown parameter '{name}' ({expected})"
            )));
        }
        let result = visitor.visit_map(self.map(skip));
        result.map_err(|e| self.locate(e))
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        visitor.visit_some(self)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> DeResult<V::Value> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> DeResult<V::Value> {
        let mut children = self.children.iter();
        let result = match (children.next(), children.next()) {
            (Some((key, child)), None) => visitor.visit_enum(VariantDe {
                key,
                child,
                ctx: self.ctx,
            }),
            _ => Err(DeError::Custom(format!(
                "expected exactly one of {} under it, found {} keys",
                variants.join(", "),
                self.children.len()
            ))),
        };
        result.map_err(|e| self.locate(e))
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> DeResult<V::Value> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct seq tuple tuple_struct map identifier
    }
}

/// A group's children as map entries.
struct MapDe<'a, 't> {
    iter: std::collections::btree_map::Iter<'a, &'t str, Tree<'t>>,
    pending: Option<&'a Tree<'t>>,
    skip: Option<&'static str>,
    ctx: &'a Ctx<'a>,
}

impl<'de> MapAccess<'de> for MapDe<'_, '_> {
    type Error = DeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> DeResult<Option<K::Value>> {
        for (key, child) in self.iter.by_ref() {
            if self.skip == Some(*key) {
                continue;
            }
            self.pending = Some(child);
            return seed.deserialize((*key).into_deserializer()).map(Some);
        }
        Ok(None)
    }

    fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> DeResult<S::Value> {
        let child = self
            .pending
            .take()
            .ok_or_else(|| DeError::Custom("a value was asked for before its key".into()))?;
        seed.deserialize(ItemDe {
            child,
            ctx: self.ctx,
        })
        .map_err(|e| locate_child(e, child, self.ctx))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.iter.len())
    }
}

/// A tree node (value or group) as a deserializer.
struct ItemDe<'a, 't> {
    child: &'a Tree<'t>,
    ctx: &'a Ctx<'a>,
}

macro_rules! delegate {
    ($($method:ident($($arg:ident: $ty:ty),*);)*) => {
        $(
            fn $method<V: Visitor<'de>>(self, $($arg: $ty,)* visitor: V) -> DeResult<V::Value> {
                match self.child {
                    Tree::Leaf(name, value, _) => ValDe { name, val: Val::of(value) }
                        .$method($($arg,)* visitor),
                    Tree::Group(prefix, children) => GroupDe { prefix, children, ctx: self.ctx }
                        .$method($($arg,)* visitor),
                }
            }
        )*
    };
}

impl<'de> de::Deserializer<'de> for ItemDe<'_, '_> {
    type Error = DeError;

    delegate! {
        deserialize_any(); deserialize_bool(); deserialize_i8(); deserialize_i16();
        deserialize_i32(); deserialize_i64(); deserialize_i128(); deserialize_u8();
        deserialize_u16(); deserialize_u32(); deserialize_u64(); deserialize_u128();
        deserialize_f32(); deserialize_f64(); deserialize_char(); deserialize_str();
        deserialize_string(); deserialize_bytes(); deserialize_byte_buf(); deserialize_option();
        deserialize_unit(); deserialize_unit_struct(name: &'static str);
        deserialize_newtype_struct(name: &'static str); deserialize_seq();
        deserialize_tuple(len: usize); deserialize_tuple_struct(name: &'static str, len: usize);
        deserialize_map();
        deserialize_struct(name: &'static str, fields: &'static [&'static str]);
        deserialize_enum(name: &'static str, variants: &'static [&'static str]);
        deserialize_identifier(); deserialize_ignored_any();
    }
}

/// An enum written as a group with one key: `mode: {fixed: {speed: 1.0}}` (`mode.fixed.speed`).
struct VariantDe<'a, 't> {
    key: &'t str,
    child: &'a Tree<'t>,
    ctx: &'a Ctx<'a>,
}

impl<'de, 'a, 't> EnumAccess<'de> for VariantDe<'a, 't> {
    type Error = DeError;
    type Variant = Self;

    fn variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> DeResult<(S::Value, Self)> {
        let variant = seed.deserialize(self.key.into_deserializer())?;
        Ok((variant, self))
    }
}

impl<'de> VariantAccess<'de> for VariantDe<'_, '_> {
    type Error = DeError;

    fn unit_variant(self) -> DeResult<()> {
        Err(locate_child(
            DeError::Custom(format!("'{}' takes no parameters", self.key)),
            self.child,
            self.ctx,
        ))
    }

    fn newtype_variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> DeResult<S::Value> {
        let item = ItemDe {
            child: self.child,
            ctx: self.ctx,
        };
        seed.deserialize(item)
            .map_err(|e| locate_child(e, self.child, self.ctx))
    }

    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> DeResult<V::Value> {
        let item = ItemDe {
            child: self.child,
            ctx: self.ctx,
        };
        de::Deserializer::deserialize_tuple(item, len, visitor)
            .map_err(|e| locate_child(e, self.child, self.ctx))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> DeResult<V::Value> {
        let item = ItemDe {
            child: self.child,
            ctx: self.ctx,
        };
        de::Deserializer::deserialize_struct(item, "enum variant", fields, visitor)
            .map_err(|e| locate_child(e, self.child, self.ctx))
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::super::{ParamFile, ParamOverride};
    use super::*;

    #[derive(Debug, Deserialize, PartialEq)]
    struct Arm {
        max_velocity: f64,
        joints: Vec<String>,
        #[serde(default)]
        limits: Option<[f64; 2]>,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(rename_all = "snake_case")]
    enum Mode {
        Kinematic,
        Dynamic { gain: f64 },
    }

    #[derive(Debug, Deserialize, PartialEq)]
    struct Sim {
        friction: f64,
        seed: u64,
        enabled: bool,
        arm: Arm,
        mode: Mode,
        #[serde(default)]
        camera: Option<String>,
    }

    const SIM: &str = "\
/simulator:
  ros__parameters:
    friction: 1
    seed: 42
    enabled: on
    arm:
      max_velocity: 1.5
      joints: [a1, a2]
    mode: kinematic
/**:
  ros__parameters:
    use_sim_time: true
";

    fn params(text: &str, overrides: &[ParamOverride]) -> NodeParams {
        let file = ParamFile::parse("params/sim.yaml", text).unwrap_or_else(|e| panic!("{e}"));
        NodeParams::resolve("/simulator", &[file], overrides)
    }

    fn error<T: DeserializeOwned + fmt::Debug>(text: &str) -> String {
        params(text, &[])
            .deserialize::<T>()
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn typed_config_from_file() {
        let sim: Sim = params(SIM, &[]).deserialize().unwrap();
        assert_eq!(
            sim,
            Sim {
                friction: 1.0,
                seed: 42,
                enabled: true,
                arm: Arm {
                    max_velocity: 1.5,
                    joints: vec!["a1".into(), "a2".into()],
                    limits: None,
                },
                mode: Mode::Kinematic,
                camera: None,
            }
        );
        let text = SIM.replace("mode: kinematic", "mode: {dynamic: {gain: 2.0}}");
        let text = text.replace(
            "joints: [a1, a2]",
            "joints: [a1]\n      limits: [-1.0, 1.0]",
        );
        let sim: Sim = params(&text, &[]).deserialize().unwrap();
        assert_eq!(sim.mode, Mode::Dynamic { gain: 2.0 });
        assert_eq!(sim.arm.limits, Some([-1.0, 1.0]));
    }

    #[test]
    fn unknown_key_names_key_file_and_expected_fields() {
        let text = SIM.replace("friction: 1", "frictoin: 1\n    friction: 1");
        assert_eq!(
            error::<Sim>(&text),
            "params/sim.yaml:3: /simulator: unknown parameter 'frictoin' (expected one of: \
             friction, seed, enabled, arm, mode, camera)"
        );
        let text = SIM.replace("max_velocity", "max_velocty");
        assert_eq!(
            error::<Sim>(&text),
            "params/sim.yaml:7: /simulator: unknown parameter 'arm.max_velocty' (expected one \
             of: max_velocity, joints, limits)"
        );
        let text = SIM.replace("    arm:", "    armm: {x: 1}\n    arm:");
        assert!(error::<Sim>(&text).contains("unknown parameter 'armm.x'"));
    }

    #[test]
    fn wrong_type_names_key_and_expectation() {
        assert_eq!(
            error::<Sim>(&SIM.replace("seed: 42", "seed: -1")),
            "params/sim.yaml:4: /simulator: parameter 'seed': invalid value: integer `-1`, \
             expected u64"
        );
        assert_eq!(
            error::<Sim>(&SIM.replace("friction: 1", "friction: slippery")),
            "params/sim.yaml:3: /simulator: parameter 'friction': expected f64, found string \
             \"slippery\""
        );
        assert_eq!(
            error::<Sim>(&SIM.replace("seed: 42", "seed: 4.2")),
            "params/sim.yaml:4: /simulator: parameter 'seed': expected u64, found floating \
             point `4.2`"
        );
        assert!(
            error::<Sim>(&SIM.replace("[a1, a2]", "[1, 2]"))
                .ends_with("parameter 'arm.joints': item 0: expected a string, found integer `1` (quote it to make it a string)")
        );
        assert!(
            error::<Sim>(&SIM.replace("max_velocity: 1.5", "max_velocity: [1.5]"))
                .ends_with("parameter 'arm.max_velocity': expected f64, found a list")
        );
        let text = SIM.replace("mode: kinematic", "mode: sideways");
        assert!(error::<Sim>(&text).contains("parameter 'mode': unknown variant `sideways`"));
        let text = SIM.replace(
            "    arm:\n      max_velocity: 1.5\n      joints: [a1, a2]\n",
            "    arm: 3\n",
        );
        assert!(
            error::<Sim>(&text).ends_with(
                "parameter 'arm': expected a group of parameters arm.* (Arm), found integer `3`"
            ),
            "{}",
            error::<Sim>(&text)
        );
        let text = SIM.replace(
            "joints: [a1, a2]",
            "joints: [a1, a2]\n      limits: [1.0, 2.0, 3.0]",
        );
        assert!(
            error::<Sim>(&text)
                .ends_with("parameter 'arm.limits': the list has 3 values, expected 2")
        );
    }

    #[test]
    fn missing_key_names_node_and_files() {
        assert_eq!(
            error::<Sim>(&SIM.replace("    seed: 42\n", "")),
            "/simulator: missing parameter 'seed' (not set for this node in params/sim.yaml; \
             add it under ros__parameters, or pass -p seed:=VALUE)"
        );
        assert!(
            error::<Sim>(&SIM.replace("      max_velocity: 1.5\n", ""))
                .starts_with("/simulator: missing parameter 'arm.max_velocity'")
        );
        let none = NodeParams::resolve("/simulator", &[], &[]);
        assert!(
            none.deserialize::<Sim>()
                .unwrap_err()
                .to_string()
                .contains("no --params-file was given")
        );
    }

    #[test]
    fn command_line_values_are_located_by_their_rule() {
        let rule = ParamOverride {
            node: None,
            name: "seed".into(),
            value: ParamValue::String("x".into()),
            rule: "seed:=x".into(),
        };
        let e = params(SIM, &[rule])
            .deserialize::<Sim>()
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "--ros-args -p seed:=x: parameter 'seed': expected u64, found string \"x\""
        );
    }

    #[test]
    fn use_sim_time_is_accepted_or_passed_on() {
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        struct WithClock {
            use_sim_time: bool,
        }
        let p = params("/**:\n  ros__parameters: {use_sim_time: true}\n", &[]);
        assert!(p.deserialize::<WithClock>().unwrap().use_sim_time);
        #[derive(Debug, Deserialize)]
        struct Empty {}
        p.deserialize::<Empty>().unwrap();
        let q = params("/**:\n  ros__parameters: {x: 1}\n", &[]);
        assert_eq!(
            q.deserialize::<Empty>().unwrap_err().to_string(),
            "params/sim.yaml:2: /**: unknown parameter 'x' (this group takes no parameters)"
        );
    }

    #[test]
    fn maps_and_conflicting_names() {
        let p = params(
            "/simulator:\n  ros__parameters:\n    gains: {a: 1.0, b: 2.0}\n",
            &[],
        );
        #[derive(Debug, Deserialize)]
        struct Gains {
            gains: BTreeMap<String, f64>,
        }
        assert_eq!(p.deserialize::<Gains>().unwrap().gains.len(), 2);
        let q = params(
            "/simulator:\n  ros__parameters:\n    a: 1\n    a.b: 2\n",
            &[],
        );
        let e = q.deserialize::<Gains>().unwrap_err().to_string();
        assert!(e.contains("'a.b' and parameter 'a'"), "{e}");
        let r = params("/simulator:\n  ros__parameters:\n    'a..b': 1\n", &[]);
        assert!(
            r.deserialize::<Gains>()
                .unwrap_err()
                .to_string()
                .contains("empty part")
        );
    }
}
