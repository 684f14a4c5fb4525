//! The wall around a `.brdf` file's code, checked on what the compiler produced. The file's
//! translated code is compiled alone, in exactly the text that precedes the pass's own code in
//! every shader that carries it (`translate::confined_prefix` + its region), under a `main` that
//! only calls its BRDF. That module's SPIR-V may then hold nothing but computation: no global
//! variable but the file's parameters (Private), no storage class but Function and Private, no
//! capability or extension beyond the precision's arithmetic, no atomics, barriers, images,
//! pointers made from integers or built-in variables, and a bounded amount of per-invocation
//! memory. Since the pass's resources and macros come after that text, the same code in the
//! pass can name none of them.
use rspirv::dr::{Instruction, Module, Operand};
use rspirv::spirv::{Capability, Decoration, Op, StorageClass};
use std::collections::HashMap;

/// Per-invocation memory a file's code may declare (Function and Private variables, all
/// functions together): lavapipe keeps it on its threads' stacks, 8 or 16 lanes at a time.
pub const MAX_LOCAL_BYTES: u64 = 16 * 1024;

/// Words of SPIR-V the checked module may have (a compile budget for what follows it: the
/// driver's own compile of the pass grows with it).
pub const MAX_WORDS: usize = 1 << 20;

/// Refuses the module unless it only computes. `params`: the names of the file's parameter
/// globals (the only variables outside functions it may have).
pub fn check(words: &[u32], params: &[String]) -> Result<(), String> {
    if words.len() > MAX_WORDS {
        return Err(format!("its compiled code has {} SPIR-V words, more than the {MAX_WORDS} allowed", words.len()));
    }
    let module = rspirv::dr::load_words(words).map_err(|e| format!("its compiled code does not parse as SPIR-V ({e})"))?;
    let names = debug_names(&module);
    let types = Types::of(&module);
    let mut local = 0u64;
    for i in &module.types_global_values {
        if i.class.opcode != Op::Variable {
            continue;
        }
        let class = storage_class(i);
        let name = i.result_id.and_then(|id| names.get(&id)).cloned().unwrap_or_default();
        if class != Some(StorageClass::Private) || !params.contains(&name) {
            return Err(format!("it declares a global variable `{name}` ({class:?}): only its parameters may be global"));
        }
        local += types.pointee_bytes(i.result_type);
    }
    check_header(&module)?;
    for f in &module.functions {
        for i in f.blocks.iter().flat_map(|b| &b.instructions) {
            if !allowed(i.class.opcode) {
                return Err(format!(
                    "it uses Op{:?}, which a BRDF does not need (only arithmetic and control flow are allowed)",
                    i.class.opcode
                ));
            }
            if i.class.opcode == Op::Variable {
                if storage_class(i) != Some(StorageClass::Function) {
                    return Err(format!("it declares a variable in storage class {:?}", storage_class(i)));
                }
                local += types.pointee_bytes(i.result_type);
            }
        }
    }
    if local > MAX_LOCAL_BYTES {
        return Err(format!("its variables take {local} bytes per invocation, more than the {MAX_LOCAL_BYTES} allowed"));
    }
    Ok(())
}

/// Capabilities, extensions, imports and decorations: arithmetic of the three precisions only.
fn check_header(m: &Module) -> Result<(), String> {
    for c in &m.capabilities {
        let ok = matches!(
            c.operands.first(),
            Some(Operand::Capability(
                Capability::Shader | Capability::Float16 | Capability::Float64 | Capability::Int64 | Capability::Int16 | Capability::Int8
            ))
        );
        if !ok {
            return Err(format!("it needs the SPIR-V capability {:?}", c.operands.first()));
        }
    }
    if let Some(e) = m.extensions.first() {
        return Err(format!("it needs the SPIR-V extension {:?}", e.operands.first()));
    }
    for e in &m.ext_inst_imports {
        if !matches!(e.operands.first(), Some(Operand::LiteralString(s)) if s == "GLSL.std.450") {
            return Err(format!("it imports the instruction set {:?}", e.operands.first()));
        }
    }
    for a in &m.annotations {
        if a.operands.iter().any(|o| matches!(o, Operand::Decoration(Decoration::BuiltIn | Decoration::SpecId | Decoration::Binding))) {
            return Err("it reads a built-in variable, a specialization constant or a binding".into());
        }
    }
    if m.entry_points.len() != 1 || m.entry_points[0].operands.len() > 3 {
        return Err("its entry point has an interface (it reads or writes shader inputs or outputs)".into());
    }
    Ok(())
}

fn storage_class(i: &Instruction) -> Option<StorageClass> {
    i.operands.iter().find_map(|o| match o {
        Operand::StorageClass(c) => Some(*c),
        _ => None,
    })
}

fn debug_names(m: &Module) -> HashMap<u32, String> {
    m.debug_names
        .iter()
        .filter(|i| i.class.opcode == Op::Name)
        .filter_map(|i| match (i.operands.first(), i.operands.get(1)) {
            (Some(Operand::IdRef(id)), Some(Operand::LiteralString(s))) => Some((*id, s.clone())),
            _ => None,
        })
        .collect()
}

/// The instructions a function body may hold: arithmetic, logic, conversions, composites,
/// GLSL.std.450 calls, Function/Private memory and structured control flow.
fn allowed(op: Op) -> bool {
    control(op) || memory_and_composites(op) || arithmetic(op) || bits_and_logic(op) || comparisons_and_conversions(op)
}

/// No-ops and undefined values, debug lines, structured control flow and calls.
fn control(op: Op) -> bool {
    use Op::*;
    matches!(
        op,
        Nop | Undef
            | Line
            | NoLine
            | Label
            | Branch
            | BranchConditional
            | Switch
            | Return
            | ReturnValue
            | Unreachable
            | LoopMerge
            | SelectionMerge
            | Phi
            | FunctionCall
    )
}

/// Function/Private variables (the storage class is checked apart), composites and GLSL.std.450 calls.
fn memory_and_composites(op: Op) -> bool {
    use Op::*;
    matches!(
        op,
        Variable
            | Load
            | Store
            | AccessChain
            | InBoundsAccessChain
            | CopyObject
            | CopyLogical
            | CompositeConstruct
            | CompositeExtract
            | CompositeInsert
            | VectorShuffle
            | VectorExtractDynamic
            | VectorInsertDynamic
            | Transpose
            | Select
            | ExtInst
    )
}

/// Integer, float, vector and matrix arithmetic.
fn arithmetic(op: Op) -> bool {
    use Op::*;
    matches!(
        op,
        SNegate
            | FNegate
            | IAdd
            | FAdd
            | ISub
            | FSub
            | IMul
            | FMul
            | UMulExtended
            | SMulExtended
            | IAddCarry
            | ISubBorrow
            | UDiv
            | SDiv
            | FDiv
            | UMod
            | SRem
            | SMod
            | FRem
            | FMod
            | VectorTimesScalar
            | MatrixTimesScalar
            | VectorTimesMatrix
            | MatrixTimesVector
            | MatrixTimesMatrix
            | OuterProduct
            | Dot
    )
}

/// Bit operations, float classes and logic.
fn bits_and_logic(op: Op) -> bool {
    use Op::*;
    matches!(
        op,
        ShiftRightLogical
            | ShiftRightArithmetic
            | ShiftLeftLogical
            | BitwiseOr
            | BitwiseXor
            | BitwiseAnd
            | Not
            | BitFieldInsert
            | BitFieldSExtract
            | BitFieldUExtract
            | BitReverse
            | BitCount
            | Any
            | All
            | IsNan
            | IsInf
            | IsFinite
            | IsNormal
            | SignBitSet
            | LogicalEqual
            | LogicalNotEqual
            | LogicalOr
            | LogicalAnd
            | LogicalNot
    )
}

/// Comparisons and numeric conversions.
fn comparisons_and_conversions(op: Op) -> bool {
    use Op::*;
    matches!(
        op,
        IEqual
            | INotEqual
            | UGreaterThan
            | SGreaterThan
            | UGreaterThanEqual
            | SGreaterThanEqual
            | ULessThan
            | SLessThan
            | ULessThanEqual
            | SLessThanEqual
            | FOrdEqual
            | FUnordEqual
            | FOrdNotEqual
            | FUnordNotEqual
            | FOrdLessThan
            | FUnordLessThan
            | FOrdGreaterThan
            | FUnordGreaterThan
            | FOrdLessThanEqual
            | FUnordLessThanEqual
            | FOrdGreaterThanEqual
            | FUnordGreaterThanEqual
            | ConvertFToU
            | ConvertFToS
            | ConvertSToF
            | ConvertUToF
            | UConvert
            | SConvert
            | FConvert
            | QuantizeToF16
            | Bitcast
    )
}

/// Sizes of the module's types, for the per-invocation memory bound.
struct Types {
    defs: HashMap<u32, Instruction>,
    constants: HashMap<u32, u64>,
}

impl Types {
    fn of(m: &Module) -> Types {
        let mut defs = HashMap::new();
        let mut constants = HashMap::new();
        for i in &m.types_global_values {
            if let Some(id) = i.result_id {
                if i.class.opcode == Op::Constant {
                    if let Some(Operand::LiteralBit32(v)) = i.operands.first() {
                        constants.insert(id, *v as u64);
                    }
                }
                defs.insert(id, i.clone());
            }
        }
        Types { defs, constants }
    }

    /// Bytes of what a pointer type points to (a variable's result type is a pointer).
    fn pointee_bytes(&self, pointer: Option<u32>) -> u64 {
        let Some(p) = pointer.and_then(|id| self.defs.get(&id)) else { return 0 };
        match p.operands.get(1) {
            Some(Operand::IdRef(t)) => self.bytes(*t, 0),
            _ => 0,
        }
    }

    /// Saturating: a huge array counts as more than any bound.
    fn bytes(&self, id: u32, depth: u32) -> u64 {
        let Some(t) = self.defs.get(&id) else { return 0 };
        if depth > 32 {
            return u64::MAX;
        }
        let id_at = |k: usize| match t.operands.get(k) {
            Some(Operand::IdRef(x)) => *x,
            _ => 0,
        };
        let lit_at = |k: usize| match t.operands.get(k) {
            Some(Operand::LiteralBit32(x)) => *x as u64,
            _ => 0,
        };
        match t.class.opcode {
            Op::TypeBool => 4,
            Op::TypeInt | Op::TypeFloat => lit_at(0) / 8,
            Op::TypeVector | Op::TypeMatrix => self.bytes(id_at(0), depth + 1).saturating_mul(lit_at(1)),
            Op::TypeArray => {
                let n = self.constants.get(&id_at(1)).copied().unwrap_or(u64::MAX);
                self.bytes(id_at(0), depth + 1).saturating_mul(n)
            }
            Op::TypeStruct => (0..t.operands.len()).map(|k| self.bytes(id_at(k), depth + 1)).fold(0, u64::saturating_add),
            _ => u64::MAX,
        }
    }
}

/// A second, independent reading of the words (no rspirv, no whitelist): the first thing that
/// could reach another invocation's memory or the process's, or None. The fuzz target holds
/// every module `check` accepts to it.
pub fn raw_scan(words: &[u32]) -> Option<String> {
    const PRIVATE: u32 = 6;
    const FUNCTION: u32 = 7;
    // Shader, Float16, Float64, Int64, Int16, Int8.
    const CAPABILITIES: [u32; 6] = [1, 9, 10, 11, 22, 39];
    let mut at = 5;
    while at < words.len() {
        let (count, op) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        if count == 0 || at + count > words.len() {
            return Some(format!("a malformed instruction at word {at}"));
        }
        let operand = |k: usize| words.get(at + k).copied().unwrap_or(u32::MAX);
        match op {
            10 => return Some("OpExtension".into()),
            17 if !CAPABILITIES.contains(&operand(1)) => return Some(format!("capability {}", operand(1))),
            59 if operand(3) != PRIVATE && operand(3) != FUNCTION => return Some(format!("a variable in storage class {}", operand(3))),
            117 | 120 => return Some("a pointer made from an integer (or back)".into()),
            224 | 225 => return Some("a barrier".into()),
            227..=242 | 4945 | 4946 | 5614 | 6035 => return Some(format!("an atomic operation (opcode {op})")),
            _ => {}
        }
        at += count;
    }
    None
}
