//! Native code for fused groups, by Cranelift. Each group gets an output
//! function `fn(signals: *mut f64, state: *mut f64, t: f64) -> u32`
//! (non-zero if an output is not finite), with its update phase either inside it (after the
//! finiteness test, skipped on failure) or in a function of its own. Every
//! value stays in a register between the blocks of the group.

use super::fuse::{checks, Inst, Programs};
use cranelift_codegen::ir::{condcodes::FloatCC, types, AbiParam, InstBuilder, MemFlagsData, UserFuncName, Value};
use cranelift_codegen::isa::TargetFrontendConfig;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, FuncId, Linkage, Module};
use std::collections::HashSet;

/// A compiled output phase: writes the group's outputs to the signal buffer
/// and returns non-zero if any of them is not finite.
pub(crate) type OutputFn = unsafe extern "C" fn(signals: *mut f64, state: *mut f64, t: f64) -> u32;
/// A compiled update phase: reads the signal buffer, writes the state buffer.
pub(crate) type UpdateFn = unsafe extern "C" fn(signals: *mut f64, state: *mut f64, t: f64);

/// The functions of one group.
#[derive(Clone, Copy)]
pub(crate) struct Phases {
    /// Output phase (and the update phase, if merged).
    pub output: OutputFn,
    /// The same, but storing only the signals that its own code reads back:
    /// for a group that is the whole diagram (nothing else reads the signal
    /// buffer between its ticks). Compiled only when asked for.
    pub lean: Option<OutputFn>,
    /// The update phase, unless merged into `output`.
    pub update: Option<UpdateFn>,
}

/// The compiled groups and the executable memory that holds them.
pub(crate) struct Compiled {
    module: Option<JITModule>,
    /// Per group.
    pub phases: Vec<Phases>,
}

// SAFETY: the module owns only finished machine code and its bookkeeping; it
// is never mutated after `compile`, and the code it holds touches only the
// buffers it is handed.
unsafe impl Send for Compiled {}

impl Drop for Compiled {
    fn drop(&mut self) {
        self.phases.clear();
        if let Some(m) = self.module.take() {
            // SAFETY: the function pointers into this memory were just dropped,
            // and none was handed out beyond this struct.
            unsafe { m.free_memory() };
        }
    }
}

/// Compiles every group for the host, with its lean variant if `lean`. Errors (an unsupported host, a
/// Cranelift failure) are returned as text: the caller then runs the blocks
/// through their `output`/`update` instead.
pub(crate) fn compile(groups: &[Programs], lean: bool) -> Result<Compiled, String> {
    let far = |i: &Inst| matches!(*i, Inst::Load(s) | Inst::LoadState(s) | Inst::Store(s, _) | Inst::StoreState(s, _) if s > i32::MAX as usize / 8);
    if groups.iter().flat_map(|g| g.output.iter().chain(&g.update)).any(far) {
        return Err("a buffer is too large for 32-bit offsets".into());
    }
    let mut flags = settings::builder();
    let set = |f: &mut settings::Builder, k, v| f.set(k, v).map_err(|e| e.to_string());
    set(&mut flags, "opt_level", "speed")?;
    set(&mut flags, "use_colocated_libcalls", "false")?;
    set(&mut flags, "is_pic", "false")?;
    let isa = cranelift_native::builder()
        .map_err(|e| format!("host not supported by cranelift: {e}"))?
        .finish(settings::Flags::new(flags))
        .map_err(|e| e.to_string())?;
    let mut module = JITModule::new(JITBuilder::with_isa(isa, default_libcall_names()));
    let ptr = module.target_config().pointer_type();
    let mut update_sig = module.make_signature();
    update_sig.params.push(AbiParam::new(ptr));
    update_sig.params.push(AbiParam::new(ptr));
    update_sig.params.push(AbiParam::new(types::F64));
    let mut output_sig = update_sig.clone();
    output_sig.returns.push(AbiParam::new(types::I32));
    let mut ctx = module.make_context();
    let mut fctx = FunctionBuilderContext::new();
    let mut define =
        |module: &mut JITModule, name: String, sig: &_, body: &dyn Fn(FunctionBuilder, TargetFrontendConfig)| {
            let id = module.declare_function(&name, Linkage::Local, sig).map_err(|e| e.to_string())?;
            ctx.func.signature = Clone::clone(sig);
            ctx.func.name = UserFuncName::user(0, id.as_u32());
            body(FunctionBuilder::new(&mut ctx.func, &mut fctx), module.target_config());
            module.define_function(id, &mut ctx).map_err(|e| format!("{e:?}"))?;
            module.clear_context(&mut ctx);
            Ok::<FuncId, String>(id)
        };
    let mut ids = Vec::with_capacity(groups.len());
    for (gi, g) in groups.iter().enumerate() {
        let output =
            define(&mut module, format!("group{gi}_output"), &output_sig, &|b, t| emit_output(b, g, &|_| true, t))?;
        let lean = if lean {
            let read_back: HashSet<usize> = g
                .output
                .iter()
                .chain(&g.update)
                .filter_map(|i| if let Inst::Load(s) = *i { Some(s) } else { None })
                .collect();
            Some(define(&mut module, format!("group{gi}_lean"), &output_sig, &|b, t| {
                emit_output(b, g, &|s| read_back.contains(&s), t)
            })?)
        } else {
            None
        };
        let update = if g.update.is_empty() {
            None
        } else {
            Some(define(&mut module, format!("group{gi}_update"), &update_sig, &|mut b, t| {
                let entry = entry(&mut b);
                let mut vals = Vec::with_capacity(g.update.len());
                emit(&mut b, entry, &g.update, &mut vals, &|_| true);
                b.ins().return_(&[]);
                b.seal_all_blocks();
                b.finalize(t);
            })?)
        };
        ids.push((output, lean, update));
    }
    module.finalize_definitions().map_err(|e| e.to_string())?;
    let code = |id: FuncId| module.get_finalized_function(id);
    // SAFETY: the functions were declared with `output_sig` and `update_sig`:
    // the platform C ABI for two pointers and an f64, and a u32 result or none.
    let phases = ids
        .iter()
        .map(|&(o, l, u)| unsafe {
            Phases {
                output: std::mem::transmute::<*const u8, OutputFn>(code(o)),
                lean: l.map(|l| std::mem::transmute::<*const u8, OutputFn>(code(l))),
                update: u.map(|u| std::mem::transmute::<*const u8, UpdateFn>(code(u))),
            }
        })
        .collect();
    Ok(Compiled { module: Some(module), phases })
}

/// The entry block, with the parameters: signals, state, t.
fn entry(b: &mut FunctionBuilder) -> [Value; 3] {
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    b.switch_to_block(entry);
    let p = b.block_params(entry);
    [p[0], p[1], p[2]]
}

/// The output function: the output code (with the merged update code, if
/// any), then the finiteness test: the sum of `v - v` over the values
/// [`checks`] picks is NaN exactly when a stored value is not finite. Stores
/// to signal slot `s` are emitted only if `store(s)`.
fn emit_output(mut b: FunctionBuilder, g: &Programs, store: &dyn Fn(usize) -> bool, t: TargetFrontendConfig) {
    let ptrs = entry(&mut b);
    let mut vals = Vec::with_capacity(g.output.len());
    emit(&mut b, ptrs, &g.output, &mut vals, store);
    let mut terms: Vec<Value> = checks(&g.output).iter().map(|&i| vals[i as usize]).collect();
    terms = terms.into_iter().map(|v| b.ins().fsub(v, v)).collect();
    // A balanced tree of sums: short, and off the arithmetic's critical path.
    while terms.len() > 1 {
        terms = terms.chunks(2).map(|p| if p.len() == 2 { b.ins().fadd(p[0], p[1]) } else { p[0] }).collect();
    }
    let bad = match terms.first() {
        Some(&d) => b.ins().fcmp(FloatCC::Unordered, d, d),
        None => b.ins().iconst(types::I8, 0),
    };
    let bad = b.ins().uextend(types::I32, bad);
    b.ins().return_(&[bad]);
    b.seal_all_blocks();
    b.finalize(t);
}

/// Emits `prog` (whose value indices continue `vals`) into the current block.
fn emit(
    b: &mut FunctionBuilder,
    [signals, state, t]: [Value; 3],
    prog: &[Inst],
    vals: &mut Vec<Value>,
    store: &dyn Fn(usize) -> bool,
) {
    let mem = MemFlagsData::trusted();
    let off = |slot: usize| (slot * 8) as i32;
    for inst in prog {
        let v = |i: u32| vals[i as usize];
        let value = match *inst {
            Inst::Load(s) => b.ins().load(types::F64, mem, signals, off(s)),
            Inst::LoadState(s) => b.ins().load(types::F64, mem, state, off(s)),
            Inst::Const(c) => b.ins().f64const(c),
            Inst::Time => t,
            Inst::Add(x, y) => b.ins().fadd(v(x), v(y)),
            Inst::Sub(x, y) => b.ins().fsub(v(x), v(y)),
            Inst::Mul(x, y) => b.ins().fmul(v(x), v(y)),
            Inst::Div(x, y) => b.ins().fdiv(v(x), v(y)),
            Inst::Neg(x) => b.ins().fneg(v(x)),
            Inst::Sqrt(x) => b.ins().sqrt(v(x)),
            Inst::SelectLt(x, y, t, o) => {
                let c = b.ins().fcmp(FloatCC::LessThan, v(x), v(y));
                b.ins().select(c, v(t), v(o))
            }
            Inst::Store(s, x) => {
                if store(s) {
                    b.ins().store(mem, v(x), signals, off(s));
                }
                v(x)
            }
            Inst::StoreState(s, x) => {
                b.ins().store(mem, v(x), state, off(s));
                v(x)
            }
        };
        vals.push(value);
    }
}
