//! Unit tests of the compiled schedule's pieces: validation of a lowering,
//! the finiteness-test placement and the merged program order.

use super::fuse::{checks, Group, Inst, Member};
use super::{validate, Code, Lowered};
use crate::port::{InputPort, OutputPort, PortType};

fn ports(feedthrough: bool) -> (Vec<InputPort>, Vec<OutputPort>) {
    let u = if feedthrough {
        InputPort::feedthrough("u", PortType::Vec3, "", "")
    } else {
        InputPort::state("u", PortType::Vec3, "", "")
    };
    (vec![u], vec![OutputPort::new("y", PortType::F64, "", "")])
}

fn passthrough(elem: usize) -> Lowered {
    let mut output = Code::default();
    let u = output.input(0, elem);
    output.output(0, 0, u);
    Lowered { output, ..Default::default() }
}

#[test]
fn a_well_formed_lowering_validates() {
    let (i, o) = ports(true);
    assert_eq!(validate(&passthrough(2), &i, &o), Ok(()));
}

#[test]
fn malformed_lowerings_are_rejected_with_the_reason() {
    let (i, o) = ports(true);
    let err = |l: &Lowered, i: &[InputPort]| validate(l, i, &o).unwrap_err();
    assert!(err(&passthrough(3), &i).contains("has 3 elements"));
    let (state_in, _) = ports(false);
    assert!(err(&passthrough(0), &state_in).contains("not direct feedthrough"));
    let mut twice = passthrough(0);
    let v = twice.output.konst(1.0);
    twice.output.output(0, 0, v);
    assert!(err(&twice, &i).contains("written 2 times"));
    assert!(err(&Lowered::default(), &i).contains("written 0 times"));
    let mut no_state = passthrough(0);
    let v = no_state.update.konst(1.0);
    no_state.update.set_state(0, v);
    assert!(err(&no_state, &i).contains("the state has 0 elements"));
    let mut in_output = passthrough(0);
    in_output.state = vec![0.0];
    let v = in_output.output.konst(1.0);
    in_output.output.set_state(0, v);
    assert!(err(&in_output, &i).contains("state written in output"));
    let mut not_a_value = passthrough(0);
    let store = super::V(1); // the `Output` op, not a value
    not_a_value.output.neg(store);
    assert!(err(&not_a_value, &i).contains("not an earlier value"));
}

#[test]
fn only_values_that_can_hide_a_non_finite_one_are_tested() {
    use Inst::*;
    // x = load; y = 2 x; z = y + x: both stored. z depends on y and x, so a
    // non-finite x or y makes z non-finite: only z is tested.
    let chain = [Load(0), Const(2.0), Mul(1, 0), Store(1, 2), Add(2, 0), Store(2, 4)];
    assert_eq!(checks(&chain), vec![4]);
    // A select can drop a NaN, and so can a denominator: their operands keep a test.
    let select = [Load(0), Const(0.0), SelectLt(0, 1, 1, 0), Store(1, 0), Store(2, 2)];
    assert_eq!(checks(&select), vec![0, 2]);
    let div = [Load(0), Load(1), Div(0, 1), Store(2, 1), Store(3, 2)];
    assert_eq!(checks(&div), vec![1, 2]);
    // A numerator is carried.
    let num = [Load(0), Load(1), Div(0, 1), Store(2, 0), Store(3, 2)];
    assert_eq!(checks(&num), vec![2]);
}

#[test]
fn a_merged_update_follows_the_last_block_it_reads() {
    // Block 0: a delay (y = x; x' = u, u fed by block 1's output slot 1).
    // Block 1: a pass-through of block 0's output (slot 0) to slot 1.
    let mut delay = Lowered { state: vec![0.0], ..Default::default() };
    let x = delay.output.state(0);
    delay.output.output(0, 0, x);
    let u = delay.update.input(0, 0);
    delay.update.set_state(0, u);
    let member = |block, lowered, input_slot, output_slot| Member {
        block,
        lowered,
        input_slot: vec![input_slot],
        output_slot: vec![output_slot],
        state_base: 0,
    };
    let g = Group { members: vec![member(0, delay, 1, 0), member(1, passthrough(0), 0, 1)] };
    let merged = g.programs(true);
    use Inst::*;
    // The update's input is block 1's value (op 0, passed through), not a reload of slot 1.
    assert_eq!(merged.output, vec![LoadState(0), Store(0, 0), Store(1, 0), StoreState(0, 0)]);
    assert!(merged.update.is_empty());
    let separate = g.programs(false);
    assert_eq!(separate.output, vec![LoadState(0), Store(0, 0), Store(1, 0)]);
    assert_eq!(separate.update, vec![Load(1), StoreState(0, 0)]);
}
