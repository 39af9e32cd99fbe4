//! Value types of the file format that check themselves while they are read, so a bad value is
//! reported with the path and position of the value itself: finite numbers, ranges, fixed-size
//! arrays, rotations and scales.

use glam::{Quat, Vec2, Vec3, Vec4};
use serde::de::{self, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// Formats a number the way it was probably written: `2`, `-0.5`, `1e39`.
pub(super) fn show(v: f64) -> String {
    // serde_json's fast float parsing can be one ulp off (1e-45 reads as 1.0000000000000001e-45):
    // 15 significant digits are all anyone writes.
    let v: f64 = format!("{v:.14e}").parse().unwrap_or(v);
    if v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A number with a constraint, read from any JSON number.
struct NumVisitor {
    expecting: &'static str,
    ok: fn(f64) -> bool,
}

impl<'de> Visitor<'de> for NumVisitor {
    type Value = f32;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.expecting)
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f32, E> {
        if !(v as f32).is_finite() {
            // Saying "expected a number >= 0, found 1e39" would be true and no help at all.
            return Err(E::custom(format!(
                "expected {}, found {}, beyond the 3.4e38 limit of 32-bit floats",
                self.expecting,
                show(v)
            )));
        }
        if (self.ok)(v) {
            Ok(v as f32)
        } else {
            Err(E::custom(format!("expected {}, found {}", self.expecting, show(v))))
        }
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f32, E> {
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f32, E> {
        self.visit_f64(v as f64)
    }
}

macro_rules! number_type {
    ($(#[$doc:meta])* $name:ident, $expecting:literal, $ok:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name(pub f32);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                d.deserialize_f64(NumVisitor { expecting: $expecting, ok: $ok }).map($name)
            }
        }
    };
}

number_type!(
    /// Any finite number.
    Num, "a number", |_| true);
number_type!(
    /// A number > 0.
    Positive, "a number > 0", |v| v > 0.0);
number_type!(
    /// A number >= 0.
    NonNegative, "a number >= 0", |v| v >= 0.0);
number_type!(
    /// A number in [0, 1].
    Unit, "a number from 0 to 1", |v| (0.0..=1.0).contains(&v));

number_type!(
    /// A number other than 0 (a scale component).
    NonZero, "a non-zero number", |v| v.abs() >= 1e-8);

/// The number inside one of the constrained number types.
pub trait Number: for<'de> Deserialize<'de> {
    fn get(&self) -> f32;
}

macro_rules! impl_number {
    ($($t:ident),*) => { $(impl Number for $t { fn get(&self) -> f32 { self.0 } })* };
}
impl_number!(Num, Positive, NonNegative, Unit, NonZero);

/// Reads between `min` and `max` numbers of a JSON array, each checked by its type `T` (so a bad
/// element is reported at its own index).
fn read_numbers<'de, T: Number, A: SeqAccess<'de>>(
    mut seq: A,
    min: usize,
    max: usize,
    expecting: &str,
) -> Result<Vec<f32>, A::Error> {
    let mut out = Vec::with_capacity(max);
    while out.len() < max {
        match seq.next_element::<T>()? {
            Some(v) => out.push(v.get()),
            None => break,
        }
    }
    let mut n = out.len();
    while seq.next_element::<IgnoredAny>()?.is_some() {
        n += 1;
    }
    if n < min || n > max {
        return Err(de::Error::custom(format!("expected {expecting}, found {n} elements")));
    }
    Ok(out)
}

struct ArrayVisitor<T> {
    min: usize,
    max: usize,
    expecting: &'static str,
    elem: std::marker::PhantomData<T>,
}

fn array<T>(min: usize, max: usize, expecting: &'static str) -> ArrayVisitor<T> {
    ArrayVisitor { min, max, expecting, elem: std::marker::PhantomData }
}

impl<'de, T: Number> Visitor<'de> for ArrayVisitor<T> {
    type Value = Vec<f32>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.expecting)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Vec<f32>, A::Error> {
        read_numbers::<T, A>(seq, self.min, self.max, self.expecting)
    }
}

/// `[x, y, z]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3(pub Vec3);

impl<'de> Deserialize<'de> for V3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_seq(array::<Num>(3, 3, "an array of 3 numbers"))?;
        Ok(V3(Vec3::from_slice(&v)))
    }
}

/// `[u, v]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V2(pub Vec2);

impl<'de> Deserialize<'de> for V2 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_seq(array::<Num>(2, 2, "an array of 2 numbers"))?;
        Ok(V2(Vec2::from_slice(&v)))
    }
}

/// A linear colour `[r, g, b]`, components >= 0 (above 1 is allowed: HDR).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub Vec3);

impl<'de> Deserialize<'de> for Rgb {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_seq(array::<NonNegative>(3, 3, "an RGB colour [r, g, b]"))?;
        Ok(Rgb(Vec3::from_slice(&v)))
    }
}

/// A linear colour `[r, g, b]` or `[r, g, b, a]` (alpha defaults to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgba(pub Vec4);

impl<'de> Deserialize<'de> for Rgba {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_seq(array::<NonNegative>(3, 4, "an RGB or RGBA colour"))?;
        Ok(Rgba(Vec4::new(v[0], v[1], v[2], v.get(3).copied().unwrap_or(1.0))))
    }
}

/// `rotation`: Euler degrees `[x, y, z]` or `{"quat": [x, y, z, w]}` (normalised).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation(pub Quat);

const ROTATION_EXPECTING: &str = "Euler degrees [x, y, z] or {\"quat\": [x, y, z, w]}";

impl<'de> Deserialize<'de> for Rotation {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(RotationVisitor)
    }
}

struct RotationVisitor;

impl<'de> Visitor<'de> for RotationVisitor {
    type Value = Rotation;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(ROTATION_EXPECTING)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Rotation, A::Error> {
        let v = read_numbers::<Num, A>(seq, 3, 3, ROTATION_EXPECTING)?;
        Ok(Rotation(crate::scene::transform::quat_from_euler_degrees(Vec3::from_slice(&v))))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Rotation, A::Error> {
        let mut quat = None;
        while let Some(key) = map.next_key::<String>()? {
            if key != "quat" || quat.is_some() {
                return Err(de::Error::custom(format!("expected one field \"quat\", found \"{key}\"")));
            }
            quat = Some(map.next_value::<Quat4>()?.0);
        }
        quat.map(Rotation).ok_or_else(|| de::Error::custom("missing field \"quat\""))
    }
}

/// `[x, y, z, w]`, not all zero; normalised.
struct Quat4(Quat);

impl<'de> Deserialize<'de> for Quat4 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_seq(array::<Num>(4, 4, "a quaternion [x, y, z, w]"))?;
        let q = Quat::from_xyzw(v[0], v[1], v[2], v[3]);
        if q.length_squared() < 1e-12 || !q.is_finite() {
            return Err(de::Error::custom("expected a quaternion [x, y, z, w] of non-zero length, found zero"));
        }
        Ok(Quat4(q.normalize()))
    }
}

/// `scale`: one number (uniform) or `[x, y, z]`; negative mirrors, zero is refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale(pub Vec3);

const SCALE_EXPECTING: &str = "a non-zero scale (a number or [x, y, z])";

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ScaleVisitor)
    }
}

struct ScaleVisitor;

impl<'de> Visitor<'de> for ScaleVisitor {
    type Value = Scale;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(SCALE_EXPECTING)
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Scale, E> {
        let s = NumVisitor { expecting: SCALE_EXPECTING, ok: |v| v.abs() >= 1e-8 }.visit_f64(v)?;
        Ok(Scale(Vec3::splat(s)))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Scale, E> {
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Scale, E> {
        self.visit_f64(v as f64)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Scale, A::Error> {
        let v = read_numbers::<NonZero, A>(seq, 3, 3, SCALE_EXPECTING)?;
        Ok(Scale(Vec3::from_slice(&v)))
    }
}
