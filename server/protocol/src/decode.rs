//! A bounded serde deserializer for bincode's classic layout (what [`crate::encode`] writes).
//!
//! Why not bincode's own decoder: bincode 2.0.1 (its last release; 3.0 is a tombstone) trusts a
//! string's length and allocates it before reading, and its only limit is a compile-time
//! constant (`Decoder` is sealed), so a 36-byte request could ask for 127 TB. Here every length
//! is checked against the bytes that remain and against the caller's limit before anything is
//! allocated, and an error names the field it is in (`Open.task_overrides`). Encoding stays with
//! bincode; the tests check that both agree on every message.

use std::fmt;

use serde::de::{self, DeserializeSeed, IntoDeserializer, Visitor};

/// Why a message did not decode: the field path, what was found and what was expected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DecodeError {
    /// Where in the message, e.g. `Request::Open.task_overrides`; empty at the top.
    pub path: String,
    /// What was wrong.
    pub message: String,
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

impl std::error::Error for DecodeError {}

impl de::Error for DecodeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        DecodeError {
            path: String::new(),
            message: msg.to_string(),
        }
    }
}

/// Decodes `bytes` as one `T` that uses every byte; no length in the message may exceed `limit`
/// bytes or the bytes that remain.
pub fn decode_bounded<'de, T: de::Deserialize<'de>>(
    bytes: &'de [u8],
    limit: usize,
) -> Result<T, DecodeError> {
    let mut d = Deserializer {
        input: bytes,
        at: 0,
        limit,
        path: Vec::new(),
    };
    let value = T::deserialize(&mut d).map_err(|e| d.locate(e))?;
    if d.at != bytes.len() {
        return Err(DecodeError {
            path: String::new(),
            message: format!(
                "{} trailing bytes after the message (it ends at byte {})",
                bytes.len() - d.at,
                d.at
            ),
        });
    }
    Ok(value)
}

struct Deserializer<'de> {
    input: &'de [u8],
    at: usize,
    limit: usize,
    /// Field names from the top of the message to the value being read.
    path: Vec<&'static str>,
}

impl<'de> Deserializer<'de> {
    /// Adds the current field path to an error that has none yet.
    fn locate(&self, mut e: DecodeError) -> DecodeError {
        if e.path.is_empty() {
            e.path = self.path.join(".");
        }
        e
    }

    fn fail(&self, message: String) -> DecodeError {
        DecodeError {
            path: self.path.join("."),
            message,
        }
    }

    fn remaining(&self) -> usize {
        self.input.len() - self.at
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'de [u8], DecodeError> {
        if n > self.remaining() {
            return Err(self.fail(format!(
                "{what} needs {n} bytes at byte {}; the message has {} left",
                self.at,
                self.remaining()
            )));
        }
        let out = &self.input[self.at..self.at + n];
        self.at += n;
        Ok(out)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], DecodeError> {
        Ok(self.take(N, what)?.try_into().expect("took N bytes"))
    }

    /// A u64 length prefix, checked before anything the length sizes is allocated: each
    /// element of our messages takes at least `min_element_bytes` bytes.
    fn length(&mut self, min_element_bytes: usize) -> Result<usize, DecodeError> {
        let at = self.at;
        let n = u64::from_le_bytes(self.array("a length (u64)")?);
        let need = (n as u128) * (min_element_bytes as u128);
        if need > self.limit as u128 {
            return Err(self.fail(format!(
                "length {n} at byte {at} is over the message limit of {} bytes",
                self.limit
            )));
        }
        if need > self.remaining() as u128 {
            return Err(self.fail(format!(
                "length {n} at byte {at} needs at least {need} bytes; the message has {} left",
                self.remaining()
            )));
        }
        Ok(n as usize)
    }

    fn string(&mut self) -> Result<&'de str, DecodeError> {
        let n = self.length(1)?;
        let at = self.at;
        let bytes = self.take(n, "a string")?;
        std::str::from_utf8(bytes)
            .map_err(|e| self.fail(format!("the string at byte {at} is not UTF-8 ({e})")))
    }
}

macro_rules! fixed {
    ($method:ident, $visit:ident, $ty:ty) => {
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
            let b = self.array::<{ std::mem::size_of::<$ty>() }>(stringify!($ty))?;
            visitor.$visit(<$ty>::from_le_bytes(b))
        }
    };
}

macro_rules! unsupported {
    ($($method:ident),*) => {$(
        fn $method<V: Visitor<'de>>(self, _: V) -> Result<V::Value, DecodeError> {
            Err(self.fail(concat!("the protocol has no ", stringify!($method)).into()))
        }
    )*};
}

impl<'de> de::Deserializer<'de> for &mut Deserializer<'de> {
    type Error = DecodeError;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, DecodeError> {
        Err(self.fail("the layout is not self-describing".into()))
    }

    fixed!(deserialize_u8, visit_u8, u8);
    fixed!(deserialize_u16, visit_u16, u16);
    fixed!(deserialize_u32, visit_u32, u32);
    fixed!(deserialize_u64, visit_u64, u64);
    fixed!(deserialize_i8, visit_i8, i8);
    fixed!(deserialize_i16, visit_i16, i16);
    fixed!(deserialize_i32, visit_i32, i32);
    fixed!(deserialize_i64, visit_i64, i64);
    fixed!(deserialize_f32, visit_f32, f32);
    fixed!(deserialize_f64, visit_f64, f64);

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        let at = self.at;
        match self.array::<1>("bool")?[0] {
            0 => visitor.visit_bool(false),
            1 => visitor.visit_bool(true),
            b => Err(self.fail(format!("byte {at} is {b}; a bool is 0 or 1"))),
        }
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        visitor.visit_borrowed_str(self.string()?)
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        visitor.visit_borrowed_str(self.string()?)
    }

    fn deserialize_bytes<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        let n = self.length(1)?;
        visitor.visit_borrowed_bytes(self.take(n, "bytes")?)
    }

    fn deserialize_byte_buf<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        self.deserialize_bytes(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        let at = self.at;
        match self.array::<1>("an option tag")?[0] {
            0 => visitor.visit_none(),
            1 => visitor.visit_some(self),
            b => Err(self.fail(format!("byte {at} is {b}; an option tag is 0 or 1"))),
        }
    }

    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        visitor.visit_unit()
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        visitor.visit_unit()
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DecodeError> {
        // Every element type of the protocol takes at least one byte.
        let len = self.length(1)?;
        visitor.visit_seq(Seq {
            de: self,
            left: len,
            fields: None,
        })
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        visitor.visit_seq(Seq {
            de: self,
            left: len,
            fields: None,
        })
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        visitor.visit_seq(Seq {
            de: self,
            left: fields.len(),
            fields: Some(fields),
        })
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        let at = self.at;
        let tag = u32::from_le_bytes(self.array(&format!("the {name} tag (u32)"))?);
        let Some(&variant) = variants.get(tag as usize) else {
            return Err(self.fail(format!(
                "{name} tag {tag} at byte {at}; expected 0 to {} ({})",
                variants.len().saturating_sub(1),
                variants.join(", ")
            )));
        };
        self.path.push(variant);
        let value = visitor.visit_enum(Enum { de: self, tag })?;
        self.path.pop();
        Ok(value)
    }

    unsupported!(
        deserialize_char,
        deserialize_map,
        deserialize_identifier,
        deserialize_ignored_any
    );
}

/// The elements of a sequence, tuple or struct (a struct's fields are its elements, in order).
struct Seq<'a, 'de> {
    de: &'a mut Deserializer<'de>,
    left: usize,
    fields: Option<&'static [&'static str]>,
}

impl<'de> de::SeqAccess<'de> for Seq<'_, 'de> {
    type Error = DecodeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, DecodeError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        let Some(fields) = self.fields else {
            return seed.deserialize(&mut *self.de).map(Some);
        };
        self.de.path.push(fields[fields.len() - 1 - self.left]);
        let value = seed.deserialize(&mut *self.de)?;
        self.de.path.pop();
        Ok(Some(value))
    }

    fn size_hint(&self) -> Option<usize> {
        // A length is checked against the bytes left at one byte per element; elements of 4 or
        // more bytes reserve no more than the bytes that remain.
        Some(self.left.min(self.de.remaining() / 4))
    }
}

struct Enum<'a, 'de> {
    de: &'a mut Deserializer<'de>,
    tag: u32,
}

impl<'a, 'de> de::EnumAccess<'de> for Enum<'a, 'de> {
    type Error = DecodeError;
    type Variant = Self;

    fn variant_seed<V: DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, Self), DecodeError> {
        let index: de::value::U32Deserializer<DecodeError> = self.tag.into_deserializer();
        Ok((seed.deserialize(index)?, self))
    }
}

impl<'de> de::VariantAccess<'de> for Enum<'_, 'de> {
    type Error = DecodeError;

    fn unit_variant(self) -> Result<(), DecodeError> {
        Ok(())
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(
        self,
        seed: T,
    ) -> Result<T::Value, DecodeError> {
        seed.deserialize(&mut *self.de)
    }

    fn tuple_variant<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        de::Deserializer::deserialize_tuple(&mut *self.de, len, visitor)
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DecodeError> {
        de::Deserializer::deserialize_struct(&mut *self.de, "", fields, visitor)
    }
}
