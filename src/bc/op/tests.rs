use super::*;

/// One instruction of every opcode, its operands 1, 2, 3, ... (function ids and the leg valid).
pub(crate) fn one_of_each() -> Vec<Op> {
    INSTRUCTIONS
        .iter()
        .map(|info| {
            let x: Vec<u16> =
                info.operands.iter().enumerate().map(|(i, o)| if o.kind.is_register() || o.kind == Kind::Joint { 1 + i as u16 } else { 1 }).collect();
            Op::from_operands(info.opcode, &x).expect("valid operands")
        })
        .collect()
}

#[test]
fn opcodes_run_from_one_in_table_order() {
    for (k, info) in INSTRUCTIONS.iter().enumerate() {
        assert_eq!(info.opcode as usize, k + 1, "{}", info.variant);
        assert!(info.operands.len() <= MAX_OPERANDS, "{}", info.variant);
    }
    assert_eq!(Op::from_operands(0, &[]), Err(Bad::Opcode));
    assert_eq!(Op::from_operands(INSTRUCTIONS.len() as u8 + 1, &[0; MAX_OPERANDS]), Err(Bad::Opcode));
}

#[test]
fn an_instruction_is_its_opcode_and_operands() {
    for op in one_of_each() {
        let (x, n) = op.operands();
        assert_eq!(n, op.info().operands.len());
        assert_eq!(Op::from_operands(op.opcode(), &x[..n]), Ok(op));
        assert_eq!(format!("{op:?}").split([' ', '{']).next(), Some(op.info().variant));
    }
}

#[test]
fn every_operand_appears_once_in_its_disassembly() {
    for info in INSTRUCTIONS {
        let mut rest = info.syntax.to_string();
        for o in info.operands {
            let slot = format!("{{{}}}", o.name);
            assert_eq!(rest.matches(&slot).count(), 1, "{} in `{}`", o.name, info.syntax);
            rest = rest.replace(&slot, "");
        }
        assert!(!rest.contains('{'), "`{}` names a field it does not have", info.syntax);
    }
}

#[test]
fn function_ids_and_the_leg_are_checked() {
    assert_eq!(Op::from_operands(8, &[10, 1, 2]), Err(Bad::Function(0)));
    assert_eq!(Op::from_operands(9, &[3, 1, 2, 3]), Err(Bad::Function(0)));
    assert_eq!(Op::from_operands(16, &[4, 1, 2, 3]), Err(Bad::Leg(0)));
    assert_eq!(Op::from_operands(9, &[2, 1, 2, 3]), Ok(Op::Call2 { f: Func::Max, dst: 1, a: 2, b: 3 }));
}

#[test]
fn reads_and_writes_follow_the_kinds() {
    let op = Op::FourierTerm { pos: 1, vel: 2, amp: 3, omega: 4, phase: 5, offset: 6 };
    assert_eq!(op.reads().collect::<Vec<_>>(), [1, 2, 3, 4, 5, 6]);
    assert_eq!(op.writes().collect::<Vec<_>>(), [1, 2]);
    let op = Op::Odw { leg: 3, out: 10, args: 20, geom: 40 };
    assert_eq!(op.reads().collect::<Vec<_>>(), (20..29).chain(40..44).collect::<Vec<_>>());
    assert_eq!(op.writes().collect::<Vec<_>>(), (10..16).collect::<Vec<_>>());
    assert_eq!(op.joint(), None);
    let op = Op::Emit { joint: 7, pos: 1, vel: 2, kp: 3, ki: 4, kd: 5 };
    assert_eq!((op.joint(), op.writes().count()), (Some(7), 0));
    assert_eq!(op.map_registers(|r| r + 100), Op::Emit { joint: 7, pos: 101, vel: 102, kp: 103, ki: 104, kd: 105 });
}
