//! The rule table: one row per rule id, in id order, unique names, and the report of
//! unconfirmed rules that contributed cycles.
use crate::common;
use c40_emulator::cpu::{Confirmation, RuleId, N_RULES, RULES};
use c40_emulator::isa::Op;
use common::*;

#[test]
fn one_row_per_rule_in_id_order() {
    assert_eq!(RULES.len(), N_RULES);
    for (k, r) in RULES.iter().enumerate() {
        assert_eq!(r.id as usize, k, "{}", r.name);
        assert!(!r.description.is_empty() && !r.source.is_empty() && !r.cycles.is_empty());
    }
    let mut names: Vec<_> = RULES.iter().map(|r| r.name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), N_RULES);
}

#[test]
fn unconfirmed_contributions_are_reported() {
    // A standard branch (C3x-only rule) and an interlock (C3x-only) in a short program.
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0x2FFC00, &[gen(Op::LDI, imm(5), AR2), gen(Op::LDI, sind(0x18, 2, 0), R0), br(Op::BR, 0, 0x2FFC10)]);
    cpu.pc = 0x2FFC00;
    cpu.run(&mut bus, 3);
    let u = cpu.unconfirmed_contributions();
    let names: Vec<_> = u.iter().map(|(r, n)| (r.name, *n)).collect();
    assert!(names.contains(&("flow.standard", 3)), "{names:?}");
    assert!(names.contains(&("reg.write_then_address", 2)), "{names:?}");
    assert!(u.iter().all(|(r, _)| r.confirmed != Confirmation::C4xGuide));
    // Clearing restarts the count.
    cpu.clear_rule_counters();
    assert_eq!(cpu.rule_cycles().iter().sum::<u64>(), 0);
    assert_eq!(cpu.rule_cycles()[RuleId::Base as usize], 0);
}
