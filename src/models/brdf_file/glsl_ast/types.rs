//! The small type system of the f16 conversions: the types of the subset a `.brdf` shader
//! writes (scalars, vectors, matrices, structs, arrays), read from the tree's type specifiers,
//! and the result types of operators and built-in functions. `Float` is the source's `float`,
//! that is the precision's float.

use glsl_lang::ast::{self, TypeSpecifierNonArrayData as T};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    Bool,
    Int,
    UInt,
    Float,
    Double,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Ty {
    Scalar(Base),
    Vec(Base, u8),
    /// Columns, rows.
    Mat(Base, u8, u8),
    Struct(String),
    Array(Box<Ty>),
    Void,
    Unknown,
}

impl Ty {
    pub const FLOAT: Ty = Ty::Scalar(Base::Float);
    pub const INT: Ty = Ty::Scalar(Base::Int);
    pub const BOOL: Ty = Ty::Scalar(Base::Bool);

    pub fn base(&self) -> Option<Base> {
        match self {
            Ty::Scalar(b) | Ty::Vec(b, _) | Ty::Mat(b, _, _) => Some(*b),
            _ => None,
        }
    }

    /// A scalar, vector or matrix of the precision's float.
    pub fn is_float(&self) -> bool {
        self.base() == Some(Base::Float)
    }

    /// An int or uint scalar or vector: what GLSL converts implicitly to float.
    pub fn is_int(&self) -> bool {
        matches!(self, Ty::Scalar(Base::Int | Base::UInt) | Ty::Vec(Base::Int | Base::UInt, _))
    }

    /// The same shape with another base (matrices keep theirs).
    pub fn with_base(&self, b: Base) -> Ty {
        match self {
            Ty::Scalar(_) => Ty::Scalar(b),
            Ty::Vec(_, n) => Ty::Vec(b, *n),
            other => other.clone(),
        }
    }

    /// The f16 float type of this int shape: the conversion that wraps it.
    pub fn f16_name(&self) -> String {
        match self {
            Ty::Vec(_, n) => format!("f16vec{n}"),
            _ => "float16_t".to_string(),
        }
    }

    /// The element type of `t[i]`.
    pub fn index(&self) -> Ty {
        match self {
            Ty::Array(t) => (**t).clone(),
            Ty::Vec(b, _) => Ty::Scalar(*b),
            Ty::Mat(b, _, r) => Ty::Vec(*b, *r),
            _ => Ty::Unknown,
        }
    }

    /// `t` with `dims` array dimensions added.
    pub fn arrayed(mut self, dims: usize) -> Ty {
        for _ in 0..dims {
            self = Ty::Array(Box::new(self));
        }
        self
    }

    /// The type of specifier `ts`, its array dimensions included.
    pub fn of(ts: &ast::TypeSpecifier) -> Ty {
        let dims = ts.array_specifier.as_ref().map_or(0, |a| a.dimensions.len());
        Ty::of_non_array(&ts.ty).arrayed(dims)
    }

    pub fn of_non_array(t: &ast::TypeSpecifierNonArray) -> Ty {
        use Base::*;
        let v = |b, n| Ty::Vec(b, n);
        let m = |b, c, r| Ty::Mat(b, c, r);
        match &**t {
            T::Void => Ty::Void,
            T::Bool => Ty::Scalar(Bool),
            T::Int => Ty::Scalar(Int),
            T::UInt => Ty::Scalar(UInt),
            T::Float => Ty::Scalar(Float),
            T::Double => Ty::Scalar(Double),
            T::Vec2 => v(Float, 2),
            T::Vec3 => v(Float, 3),
            T::Vec4 => v(Float, 4),
            T::DVec2 => v(Double, 2),
            T::DVec3 => v(Double, 3),
            T::DVec4 => v(Double, 4),
            T::BVec2 => v(Bool, 2),
            T::BVec3 => v(Bool, 3),
            T::BVec4 => v(Bool, 4),
            T::IVec2 => v(Int, 2),
            T::IVec3 => v(Int, 3),
            T::IVec4 => v(Int, 4),
            T::UVec2 => v(UInt, 2),
            T::UVec3 => v(UInt, 3),
            T::UVec4 => v(UInt, 4),
            T::Mat2 | T::Mat22 => m(Float, 2, 2),
            T::Mat3 | T::Mat33 => m(Float, 3, 3),
            T::Mat4 | T::Mat44 => m(Float, 4, 4),
            T::Mat23 => m(Float, 2, 3),
            T::Mat24 => m(Float, 2, 4),
            T::Mat32 => m(Float, 3, 2),
            T::Mat34 => m(Float, 3, 4),
            T::Mat42 => m(Float, 4, 2),
            T::Mat43 => m(Float, 4, 3),
            T::DMat2 | T::DMat22 => m(Double, 2, 2),
            T::DMat3 | T::DMat33 => m(Double, 3, 3),
            T::DMat4 | T::DMat44 => m(Double, 4, 4),
            T::DMat23 => m(Double, 2, 3),
            T::DMat24 => m(Double, 2, 4),
            T::DMat32 => m(Double, 3, 2),
            T::DMat34 => m(Double, 3, 4),
            T::DMat42 => m(Double, 4, 2),
            T::DMat43 => m(Double, 4, 3),
            T::Struct(s) => s.name.as_ref().map_or(Ty::Unknown, |n| Ty::Struct(n.0.to_string())),
            T::TypeName(n) => Ty::Struct(n.0.to_string()),
            _ => Ty::Unknown,
        }
    }
}

/// The type of `l op r` for an arithmetic operator (`*` when `mult`), the operands being of the
/// same base after conversion.
pub fn arith(l: &Ty, r: &Ty, mult: bool) -> Ty {
    let base = match (l.base(), r.base()) {
        (None, _) | (_, None) => {
            return if l.is_float() {
                l.clone()
            } else if r.is_float() {
                r.clone()
            } else {
                Ty::Unknown
            }
        }
        (Some(Base::Float), _) | (_, Some(Base::Float)) => Base::Float,
        (Some(Base::Double), _) | (_, Some(Base::Double)) => Base::Double,
        (Some(a), Some(_)) => a,
    };
    match (l, r) {
        (Ty::Mat(_, _, rows), Ty::Vec(..)) if mult => Ty::Vec(base, *rows),
        (Ty::Vec(..), Ty::Mat(_, cols, _)) if mult => Ty::Vec(base, *cols),
        (Ty::Mat(_, _, rows), Ty::Mat(_, cols, _)) if mult => Ty::Mat(base, *cols, *rows),
        (Ty::Scalar(_), other) => other.with_base(base),
        (other, _) => other.with_base(base),
    }
}

/// Built-in functions whose int arguments are meant as ints: never converted.
pub fn keeps_int_args(name: &str) -> bool {
    matches!(
        name,
        "ldexp"
            | "frexp"
            | "bitfieldExtract"
            | "bitfieldInsert"
            | "intBitsToFloat"
            | "uintBitsToFloat"
            | "int16BitsToFloat16"
            | "uint16BitsToFloat16"
            | "packHalf2x16"
            | "unpackHalf2x16"
    )
}

/// Built-ins computed per component in the type of their arguments (float if any is float,
/// else int): their int arguments meet the float ones and GLSL converts them.
pub fn is_generic(name: &str) -> bool {
    matches!(
        name,
        "radians"
            | "degrees"
            | "sin"
            | "cos"
            | "tan"
            | "asin"
            | "acos"
            | "atan"
            | "sinh"
            | "cosh"
            | "tanh"
            | "asinh"
            | "acosh"
            | "atanh"
            | "pow"
            | "exp"
            | "log"
            | "exp2"
            | "log2"
            | "sqrt"
            | "inversesqrt"
            | "abs"
            | "sign"
            | "floor"
            | "trunc"
            | "round"
            | "roundEven"
            | "ceil"
            | "fract"
            | "mod"
            | "min"
            | "max"
            | "clamp"
            | "mix"
            | "step"
            | "smoothstep"
            | "fma"
            | "normalize"
            | "faceforward"
            | "reflect"
            | "refract"
            | "cross"
            | "dFdx"
            | "dFdy"
            | "fwidth"
            | "matrixCompMult"
            | "inverse"
    )
}

/// The result type of built-in `name` called with arguments of types `args`; `Unknown` for a
/// function this table does not know.
pub fn builtin(name: &str, args: &[Ty]) -> Ty {
    let first = args.first().cloned().unwrap_or(Ty::Unknown);
    let widest = widest(args);
    match name {
        "length" | "distance" | "dot" | "determinant" => Ty::Scalar(first.base().unwrap_or(Base::Float)),
        "any" | "all" => Ty::BOOL,
        "not" | "isnan" | "isinf" | "lessThan" | "lessThanEqual" | "greaterThan" | "greaterThanEqual" | "equal" | "notEqual" => {
            first.with_base(Base::Bool)
        }
        "floatBitsToInt" | "findLSB" | "findMSB" | "bitCount" => first.with_base(Base::Int),
        "floatBitsToUint" => first.with_base(Base::UInt),
        "intBitsToFloat" | "uintBitsToFloat" => first.with_base(Base::Float),
        "ldexp" | "frexp" | "modf" => first,
        "transpose" => match first {
            Ty::Mat(b, c, r) => Ty::Mat(b, r, c),
            other => other,
        },
        "outerProduct" => match (args.first(), args.get(1)) {
            (Some(Ty::Vec(b, r)), Some(Ty::Vec(_, c))) => Ty::Mat(*b, *c, *r),
            _ => Ty::Unknown,
        },
        "mix" => match args.get(2) {
            Some(t) if t.base() == Some(Base::Bool) => first,
            _ => widest,
        },
        n if is_generic(n) => widest,
        _ => Ty::Unknown,
    }
}

/// The float type if any argument is float, in the widest shape among the arguments.
fn widest(args: &[Ty]) -> Ty {
    let base = if args.iter().any(Ty::is_float) {
        Base::Float
    } else if let Some(b) = args.iter().find_map(Ty::base) {
        b
    } else {
        return Ty::Unknown;
    };
    let shape = args.iter().find(|t| matches!(t, Ty::Mat(..))).or_else(|| args.iter().find(|t| matches!(t, Ty::Vec(..))));
    match shape {
        Some(t) => t.with_base(base),
        None => Ty::Scalar(base),
    }
}
