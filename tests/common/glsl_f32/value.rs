//! The interpreter's values and types (bool, int, float, vec2..vec4), GLSL's implicit int ->
//! float conversion, and the arithmetic: every float operation one Rust f32 operation, rounded
//! once; int with int stays int (1/2 == 0).
use glsl_lang::ast::{BinaryOpData as B, TypeSpecifier, TypeSpecifierNonArrayData as T};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ty {
    Void,
    Bool,
    Int,
    Float,
    Vec(usize),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Void,
    Bool(bool),
    Int(i32),
    Float(f32),
    /// vecN: N components (2..4) in the first N places.
    Vec(usize, [f32; 4]),
}

pub type R<T> = Result<T, String>;

/// The type a type specifier names, or what is not supported.
pub fn ty_of(t: &TypeSpecifier) -> R<Ty> {
    if t.array_specifier.is_some() {
        return Err("arrays".into());
    }
    Ok(match &t.ty.content {
        T::Void => Ty::Void,
        T::Bool => Ty::Bool,
        T::Int => Ty::Int,
        T::Float => Ty::Float,
        T::Vec2 => Ty::Vec(2),
        T::Vec3 => Ty::Vec(3),
        T::Vec4 => Ty::Vec(4),
        other => return Err(format!("type {other:?}")),
    })
}

/// The type named by a constructor's identifier (`vec3(...)` may reach us as a name).
pub fn ty_named(name: &str) -> Option<Ty> {
    Some(match name {
        "bool" => Ty::Bool,
        "int" => Ty::Int,
        "float" => Ty::Float,
        "vec2" => Ty::Vec(2),
        "vec3" => Ty::Vec(3),
        "vec4" => Ty::Vec(4),
        _ => return None,
    })
}

impl Value {
    pub fn ty(&self) -> Ty {
        match self {
            Value::Void => Ty::Void,
            Value::Bool(_) => Ty::Bool,
            Value::Int(_) => Ty::Int,
            Value::Float(_) => Ty::Float,
            Value::Vec(n, _) => Ty::Vec(*n),
        }
    }

    pub fn zero(ty: Ty) -> Value {
        match ty {
            Ty::Void => Value::Void,
            Ty::Bool => Value::Bool(false),
            Ty::Int => Value::Int(0),
            Ty::Float => Value::Float(0.0),
            Ty::Vec(n) => Value::Vec(n, [0.0; 4]),
        }
    }

    pub fn vec(c: &[f32]) -> Value {
        let mut a = [0.0; 4];
        a[..c.len()].copy_from_slice(c);
        Value::Vec(c.len(), a)
    }

    pub fn as_bool(&self) -> R<bool> {
        match self {
            Value::Bool(b) => Ok(*b),
            v => Err(format!("a {:?} where a bool is needed", v.ty())),
        }
    }

    pub fn as_int(&self) -> R<i32> {
        match self {
            Value::Int(i) => Ok(*i),
            v => Err(format!("a {:?} where an int is needed", v.ty())),
        }
    }

    /// The float components (an int converted exactly as GLSL does implicitly).
    pub fn floats(&self) -> R<Vec<f32>> {
        match self {
            Value::Int(i) => Ok(vec![*i as f32]),
            Value::Float(f) => Ok(vec![*f]),
            Value::Vec(n, c) => Ok(c[..*n].to_vec()),
            v => Err(format!("a {:?} where a float type is needed", v.ty())),
        }
    }

    pub fn as_float(&self) -> R<f32> {
        match self {
            Value::Int(i) => Ok(*i as f32),
            Value::Float(f) => Ok(*f),
            v => Err(format!("a {:?} where a float is needed", v.ty())),
        }
    }

    /// The value in type `ty` by GLSL's implicit conversions (int -> float only).
    pub fn implicit(self, ty: Ty) -> R<Value> {
        match (self, ty) {
            (v, t) if v.ty() == t => Ok(v),
            (Value::Int(i), Ty::Float) => Ok(Value::Float(i as f32)),
            (v, t) => Err(format!("no implicit conversion of {:?} to {t:?}", v.ty())),
        }
    }

    /// Applies `f` to each float component.
    pub fn map(&self, f: impl Fn(f32) -> f32) -> R<Value> {
        let c = self.floats()?;
        let m: Vec<f32> = c.iter().map(|&x| f(x)).collect();
        Ok(if matches!(self, Value::Vec(..)) { Value::vec(&m) } else { Value::Float(m[0]) })
    }
}

/// `a op b` componentwise, a scalar operand broadcast over a vector's components.
pub fn zip(a: &Value, b: &Value, f: impl Fn(f32, f32) -> f32) -> R<Value> {
    let (x, y) = (a.floats()?, b.floats()?);
    let n = x.len().max(y.len());
    if x.len() != y.len() && x.len() != 1 && y.len() != 1 {
        return Err(format!("{:?} with {:?}", a.ty(), b.ty()));
    }
    let c: Vec<f32> = (0..n).map(|i| f(x[i.min(x.len() - 1)], y[i.min(y.len() - 1)])).collect();
    Ok(if n == 1 && !matches!(a, Value::Vec(..)) && !matches!(b, Value::Vec(..)) { Value::Float(c[0]) } else { Value::vec(&c) })
}

/// `a op b` for the arithmetic, comparison and logical operators (&& and || already short
/// circuited by the caller).
pub fn binary(op: &B, a: &Value, b: &Value) -> R<Value> {
    if let (Value::Int(x), Value::Int(y)) = (a, b) {
        return int_binary(op, *x, *y);
    }
    match op {
        B::Add => zip(a, b, |x, y| x + y),
        B::Sub => zip(a, b, |x, y| x - y),
        B::Mult => zip(a, b, |x, y| x * y),
        B::Div => zip(a, b, |x, y| x / y),
        B::Lt | B::Gt | B::Lte | B::Gte => {
            let (x, y) = (a.as_float()?, b.as_float()?);
            Ok(Value::Bool(match op {
                B::Lt => x < y,
                B::Gt => x > y,
                B::Lte => x <= y,
                _ => x >= y,
            }))
        }
        B::Equal | B::NonEqual => {
            let eq = match (a, b) {
                (Value::Bool(x), Value::Bool(y)) => x == y,
                _ => a.floats()? == b.floats()?,
            };
            Ok(Value::Bool(eq == matches!(op, B::Equal)))
        }
        B::Xor => Ok(Value::Bool(a.as_bool()? != b.as_bool()?)),
        B::And => Ok(Value::Bool(a.as_bool()? && b.as_bool()?)),
        B::Or => Ok(Value::Bool(a.as_bool()? || b.as_bool()?)),
        other => Err(format!("operator {other:?} on floats")),
    }
}

fn int_binary(op: &B, x: i32, y: i32) -> R<Value> {
    let nonzero = |y: i32| if y == 0 { Err("integer division by zero".to_string()) } else { Ok(y) };
    Ok(match op {
        B::Add => Value::Int(x.wrapping_add(y)),
        B::Sub => Value::Int(x.wrapping_sub(y)),
        B::Mult => Value::Int(x.wrapping_mul(y)),
        B::Div => Value::Int(x.wrapping_div(nonzero(y)?)),
        B::Mod => Value::Int(x.wrapping_rem(nonzero(y)?)),
        B::BitAnd => Value::Int(x & y),
        B::BitOr => Value::Int(x | y),
        B::BitXor => Value::Int(x ^ y),
        B::LShift => Value::Int(x.wrapping_shl(y as u32)),
        B::RShift => Value::Int(x.wrapping_shr(y as u32)),
        B::Lt => Value::Bool(x < y),
        B::Gt => Value::Bool(x > y),
        B::Lte => Value::Bool(x <= y),
        B::Gte => Value::Bool(x >= y),
        B::Equal => Value::Bool(x == y),
        B::NonEqual => Value::Bool(x != y),
        other => return Err(format!("operator {other:?} on ints")),
    })
}

/// A constructor `ty(args)`: scalars convert (bool <-> number as GLSL's constructors do), a
/// vector from one scalar broadcasts, otherwise from the arguments' components in order.
pub fn construct(ty: Ty, args: &[Value]) -> R<Value> {
    let scalar = |v: &Value| -> R<f32> {
        Ok(match v {
            Value::Bool(b) => *b as i32 as f32,
            Value::Vec(_, c) => c[0],
            v => v.as_float()?,
        })
    };
    match (ty, args) {
        (Ty::Float, [v]) => Ok(Value::Float(scalar(v)?)),
        (Ty::Int, [Value::Bool(b)]) => Ok(Value::Int(*b as i32)),
        (Ty::Int, [v]) => Ok(Value::Int(scalar(v)? as i32)),
        (Ty::Bool, [Value::Int(i)]) => Ok(Value::Bool(*i != 0)),
        (Ty::Bool, [v]) => Ok(Value::Bool(scalar(v)? != 0.0)),
        (Ty::Vec(n), [v]) if !matches!(v, Value::Vec(..)) => Ok(Value::vec(&vec![scalar(v)?; n])),
        (Ty::Vec(n), _) => {
            let mut c = Vec::new();
            for a in args {
                match a {
                    Value::Bool(b) => c.push(*b as i32 as f32),
                    a => c.extend(a.floats()?),
                }
            }
            if c.len() < n || (c.len() > n && args.len() > 1) {
                return Err(format!("vec{n} from {} components", c.len()));
            }
            Ok(Value::vec(&c[..n]))
        }
        _ => Err(format!("constructor {ty:?} of {} arguments", args.len())),
    }
}

/// The component indices of a swizzle (`xyz`, `rgb`, `stp`).
pub fn swizzle(s: &str, len: usize) -> R<Vec<usize>> {
    s.chars()
        .map(|c| {
            let i = "xyzw".find(c).or_else(|| "rgba".find(c)).or_else(|| "stpq".find(c));
            i.filter(|&i| i < len).ok_or_else(|| format!("swizzle .{s} of a vec{len}"))
        })
        .collect()
}
