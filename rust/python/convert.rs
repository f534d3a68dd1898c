//! Derived conversion of Python configuration (the dicts of `to_config()`) into Rust values.
//!
//! The configuration types of [`super::config`] and [`super::realism`] derive
//! `serde::Deserialize`; [`from_py`] reads them from the Python object with `pythonize` and
//! tracks where a failure happened with `serde_path_to_error`, so that every error is a
//! [`SimError::Config`] naming the dotted path (`plant.rho_kg_m3`, `wind.turbulence.seed`,
//! `trajectory.terms[2].omega_rad_s`), the offending value (its Python `repr`) and why.
//!
//! This layer checks shape and type only (a number where a number belongs, three entries in
//! a 3-vector, a known `kind`); ranges are checked by the core when the value is built
//! (`AirshipParams::validate`, `Scenario::validate`, ...).
//!
//! The leaf types are strict: [`Real`] is a Python `int` or `float` (not a `bool`, not a
//! string), [`Flag`] a `bool`, [`Seed`] / [`Count`] a non-negative `int`; a fixed-size vector
//! is `[Real; K]` (a list or tuple of exactly `K` entries, sets refused: they have no order).
//! A `{"kind": ..., ...}` dict is an enum declared with [`tagged!`](crate::python::tagged).

use std::fmt;

use pyo3::prelude::*;
use serde::de::{self, DeserializeOwned, DeserializeSeed, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use serde_path_to_error::Segment;

use crate::error::SimError;

/// Longest `repr` quoted in an error message.
const MAX_REPR: usize = 200;

/// A real number: a Python `int` or `float` (including numpy's float64), not a `bool`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Real(pub f64);

impl From<Real> for f64 {
    fn from(r: Real) -> f64 {
        r.0
    }
}

/// `[Real; K]` -> `[f64; K]`.
pub fn reals<const K: usize>(a: [Real; K]) -> [f64; K] {
    a.map(|r| r.0)
}

/// `[Real; 3]` -> `Vec3`.
pub fn vec3(a: [Real; 3]) -> crate::Vec3 {
    crate::Vec3::from(reals(a))
}

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Real;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a real number")
            }
            fn visit_f64<E>(self, x: f64) -> Result<Real, E> {
                Ok(Real(x))
            }
            // Integers round to the nearest float, as Python's float(int) does.
            fn visit_i64<E>(self, x: i64) -> Result<Real, E> {
                Ok(Real(x as f64))
            }
            fn visit_u64<E>(self, x: u64) -> Result<Real, E> {
                Ok(Real(x as f64))
            }
            fn visit_i128<E>(self, x: i128) -> Result<Real, E> {
                Ok(Real(x as f64))
            }
            fn visit_u128<E>(self, x: u128) -> Result<Real, E> {
                Ok(Real(x as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// `True` or `False`.
#[derive(Clone, Copy, Debug)]
pub struct Flag(pub bool);

impl<'de> Deserialize<'de> for Flag {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Flag;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("True or False")
            }
            fn visit_bool<E>(self, x: bool) -> Result<Flag, E> {
                Ok(Flag(x))
            }
        }
        d.deserialize_any(V)
    }
}

/// A Python `int` in [0, 2^64) (not a `bool`, not a float).
#[derive(Clone, Copy, Debug)]
pub struct Seed(pub u64);

impl<'de> Deserialize<'de> for Seed {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Seed;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an integer in [0, 2^64)")
            }
            fn visit_u64<E>(self, x: u64) -> Result<Seed, E> {
                Ok(Seed(x))
            }
        }
        d.deserialize_any(V)
    }
}

/// A non-negative Python `int` that fits a `usize` (its range is checked by the core).
#[derive(Clone, Copy, Debug)]
pub struct Count(pub usize);

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Count;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a positive integer")
            }
            fn visit_u64<E: de::Error>(self, x: u64) -> Result<Count, E> {
                usize::try_from(x)
                    .map(Count)
                    .map_err(|_| reason_error("must be a positive integer that fits in usize"))
            }
        }
        d.deserialize_any(V)
    }
}

/// A keyword of the core parsed by its own `parse` (whose reason is kept).
pub trait Keyword: Sized {
    fn parse_keyword(s: &str) -> Result<Self, SimError>;
}

/// A string read as the keyword `T` (`"force"` -> `PidMode::Force`).
pub struct Word<T>(pub T);

impl<'de, T: Keyword> Deserialize<'de> for Word<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<T: Keyword> Visitor<'_> for V<T> {
            type Value = Word<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a string")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Word<T>, E> {
                T::parse_keyword(s).map(Word).map_err(|e| match e {
                    SimError::Config { reason, .. } => reason_error(reason),
                    other => reason_error(other),
                })
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

/// The `"kind"` entry of a tagged dict: one of `kinds`.
pub struct Kind(pub &'static [&'static str]);

impl<'de> DeserializeSeed<'de> for Kind {
    type Value = &'static str;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
        struct V(&'static [&'static str]);
        impl Visitor<'_> for V {
            type Value = &'static str;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a string")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<&'static str, E> {
                self.0
                    .iter()
                    .copied()
                    .find(|k| *k == s)
                    .ok_or_else(|| reason_error(format!("must be {}", one_of(self.0))))
            }
        }
        d.deserialize_any(V(self.0))
    }
}

/// `"a"`, `"a" or "b"`, `"a", "b" or "c"`.
fn one_of(kinds: &[&str]) -> String {
    let quoted: Vec<String> = kinds.iter().map(|k| format!("{k:?}")).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// The marker of an error message naming a field below the path where it was raised
/// (`"@kind: is required"`).
const FIELD_MARK: char = '@';

/// An error whose message is the reason itself (`"must be 0, 1 or 2"`), at the path where it
/// is raised.
pub fn reason_error<E: de::Error>(reason: impl fmt::Display) -> E {
    E::custom(format!("{FIELD_MARK}: {reason}"))
}

/// Read the first key of a tagged dict, which must be `"kind"` (every `to_config()` writes it
/// first, so that the variant's fields are read in the same pass, with their paths).
pub fn expect_kind_first<'de, A: MapAccess<'de>>(map: &mut A) -> Result<(), A::Error> {
    match map.next_key::<String>()? {
        Some(k) if k == "kind" => Ok(()),
        Some(_) => Err(de::Error::custom(format!(
            "{FIELD_MARK}kind: must be the first entry of the dict"
        ))),
        None => Err(de::Error::custom(format!("{FIELD_MARK}kind: is required"))),
    }
}

/// Declare an enum read from a `{"kind": "<name>", <fields of the variant>}` dict: one line
/// per variant, `"<name>" => Variant(Type)` with `Type: Deserialize`.
macro_rules! tagged {
    ($(#[$m:meta])* $vis:vis enum $name:ident { $($kind:literal => $variant:ident($ty:ty)),+ $(,)? }) => {
        $(#[$m])*
        $vis enum $name { $($variant($ty)),+ }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                const KINDS: &[&str] = &[$($kind),+];
                struct V;
                impl<'de> serde::de::Visitor<'de> for V {
                    type Value = $name;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        f.write_str("a dict with a \"kind\"")
                    }
                    fn visit_map<A: serde::de::MapAccess<'de>>(
                        self,
                        mut map: A,
                    ) -> Result<$name, A::Error> {
                        $crate::python::convert::expect_kind_first(&mut map)?;
                        let kind = map.next_value_seed($crate::python::convert::Kind(KINDS))?;
                        let rest = serde::de::value::MapAccessDeserializer::new(map);
                        $(if kind == $kind {
                            return <$ty as serde::Deserialize>::deserialize(rest).map($name::$variant);
                        })+
                        Err($crate::python::convert::reason_error("is not a known kind"))
                    }
                }
                d.deserialize_map(V)
            }
        }
    };
}
pub(crate) use tagged;

/// Names of the entries of tuples in lists: `(list path, names)`; an error in entry `j` of
/// element `k` of such a list is reported at `<list path>[k].<names[j]>`.
pub type TupleNames = &'static [(&'static str, &'static [&'static str])];

/// Read `T` from the Python object `obj` (found at `root`, "" for the top level), every
/// failure a [`SimError::Config`] naming its dotted path.
pub fn from_py<T: DeserializeOwned>(
    obj: &Bound<'_, PyAny>,
    root: &str,
    tuples: TupleNames,
) -> Result<T, SimError> {
    let mut de = pythonize::Depythonizer::from_object(obj);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let message = e.inner().to_string();
        config_error(obj, root, e.path().iter(), &message, tuples)
    })
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn repr(v: &Bound<'_, PyAny>) -> String {
    let mut r = v
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".into());
    if r.len() > MAX_REPR {
        let mut cut = MAX_REPR;
        while !r.is_char_boundary(cut) {
            cut -= 1;
        }
        r.truncate(cut);
        r.push_str("...");
    }
    r
}

/// The error for `message` raised at `segments` below `obj`.
fn config_error<'a>(
    obj: &Bound<'_, PyAny>,
    root: &str,
    segments: impl Iterator<Item = &'a Segment>,
    message: &str,
    tuples: TupleNames,
) -> SimError {
    let mut path = root.to_string();
    let mut value: Option<Bound<'_, PyAny>> = Some(obj.clone());
    // Names of the tuple entries of the list just entered / of the element just entered.
    let (mut list, mut element): (Option<&[&str]>, Option<&[&str]>) = (None, None);
    for seg in segments {
        match seg {
            Segment::Map { key } => {
                path = join(&path, key);
                value = value.and_then(|v| v.get_item(key).ok());
                list = tuples.iter().find(|(p, _)| *p == path).map(|(_, n)| *n);
                element = None;
            }
            Segment::Seq { index } => {
                match element.take().and_then(|names| names.get(*index)) {
                    Some(name) => path = join(&path, name),
                    None => path.push_str(&format!("[{index}]")),
                }
                element = list.take();
                value = value.and_then(|v| v.get_item(*index).ok());
            }
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    let (field, reason) = match message.strip_prefix(FIELD_MARK) {
        Some(rest) => match rest.split_once(": ") {
            Some(("", reason)) => (None, reason.to_string()),
            Some((field, reason)) => (Some(field.to_string()), reason.to_string()),
            None => (None, rest.to_string()),
        },
        None => match missing_field(message) {
            Some(field) => (Some(field), "is required".to_string()),
            None => (None, reason_of(message)),
        },
    };
    if let Some(field) = field {
        path = join(&path, &field);
        value = value.and_then(|v| v.get_item(&field).ok());
    }
    let shown = match (&value, reason.as_str()) {
        (_, "is required") | (None, _) => "<missing>".to_string(),
        (Some(v), _) => repr(v),
    };
    SimError::config(
        if path.is_empty() { "config" } else { &path },
        shown,
        reason,
    )
}

/// `missing field `k_p`` -> `k_p`.
fn missing_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("missing field `")?;
    rest.strip_suffix('`').map(str::to_string)
}

/// The reason of a serde or pythonize message, as "must be ..." where it says what was
/// expected.
fn reason_of(message: &str) -> String {
    if let Some(rest) = message.strip_prefix("expected sequence of length ") {
        if let Some((k, n)) = rest.split_once(", got ") {
            return format!("must have exactly {k} entries, got {n}");
        }
    }
    if message.starts_with("invalid type:")
        || message.starts_with("invalid value:")
        || message.starts_with("unknown variant")
    {
        if let Some((_, expected)) = message.rsplit_once(", expected ") {
            return format!("must be {expected}");
        }
    }
    if message.starts_with("unexpected type") && message.ends_with("'Mapping'") {
        return "must be a dict".to_string();
    }
    if message.starts_with("unexpected type") && message.ends_with("'Sequence'") {
        return "must be a list or tuple".to_string();
    }
    if message == "expected either a str or dict for enum" {
        return "must be a string".to_string();
    }
    if message.starts_with("OverflowError") {
        return format!("is out of range ({message})");
    }
    if message == "dict keys must have type str" {
        return "must be a dict with string keys".to_string();
    }
    if let Some(t) = message.strip_prefix("unsupported type ") {
        return format!("has an unsupported type ({t})");
    }
    format!("cannot be read: {message}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_say_what_was_expected() {
        assert_eq!(
            reason_of("invalid type: string \"x\", expected a real number"),
            "must be a real number"
        );
        assert_eq!(
            reason_of("expected sequence of length 3, got 2"),
            "must have exactly 3 entries, got 2"
        );
        assert_eq!(
            reason_of("unexpected type: 'list' object is not an instance of 'Mapping'"),
            "must be a dict"
        );
        assert_eq!(missing_field("missing field `k_p`").as_deref(), Some("k_p"));
        assert_eq!(one_of(&["a", "b", "c"]), "\"a\", \"b\" or \"c\"");
        assert_eq!(one_of(&["a"]), "\"a\"");
    }
}
