"""The cycle budget (docs/embedded.md, "The cycle model"): the Cortex-M4 TRM prices on a
hand-made instruction sequence, max_rate_hz from it by hand, the instruction kinds of
objdump's mnemonics, and one law's step measured on QEMU."""
from __future__ import annotations

import pytest
from talon_robotics.runtime import api
from talon_robotics.runtime.embedded import cycles, qemu
from talon_robotics.runtime.embedded.cycles import Instruction, max_rate_hz, price
from talon_robotics.runtime.plan import resolve


@pytest.mark.parametrize("mnemonic, operands, kind", [
    ("vdiv.f32", "s0, s1, s2", "fpu_divide"), ("vsqrt.f32", "s0, s1", "fpu_sqrt"),
    ("vfma.f32", "s0, s1, s2", "fpu_mac"), ("vmla.f32", "s0, s1, s2", "fpu_mac"),
    ("vmul.f32", "s0, s1, s2", "fpu"), ("vcmpe.f32", "s0, #0.0", "fpu"), ("vmrs", "APSR_nzcv, fpscr", "fpu"),
    ("vldr", "s15, [r3, #4]", "fpu_load"), ("vstr", "s0, [sp]", "fpu_load"),
    ("vmov", "r0, r1, d0", "fpu_move_pair"), ("vmov", "s0, r0", "fpu"), ("vpush", "{d8-d9}", "multiple"),
    ("ldr.w", "r3, [r0, #8]", "load"), ("ldrb", "r3, [r0]", "load"), ("str", "r3, [sp, #4]", "store"),
    ("ldrd", "r2, r3, [r0]", "pair"), ("push", "{r4, r5, lr}", "multiple"), ("pop", "{r4, pc}", "multiple"),
    ("bne.n", "8a <x>", "branch"), ("bl", "1c0 <expf>", "branch"), ("cbz", "r0, 1f0", "branch"),
    ("bx", "lr", "branch"), ("mla", "r0, r1, r2, r3", "mla"), ("udiv", "r0, r1, r2", "divide"),
    ("adds", "r0, #1", "alu"), ("it", "ne", "alu"), ("mul", "r0, r1", "alu"), ("bic.w", "r0, r0, #1", "alu"),
])
def test_instruction_kinds(mnemonic, operands, kind):
    assert cycles.kind(mnemonic, operands) == kind


def test_register_lists_count_words():
    assert cycles.registers("{r4, r5, r6, lr}") == 4
    assert cycles.registers("{r4-r7, lr}") == 5
    assert cycles.registers("{s16-s19}") == 4
    assert cycles.registers("{d8-d11}") == 8


def test_max_rate_on_a_hand_computed_sequence():
    """A made-up step of 12 instructions at 0x100.., priced by hand from the TRM's table
    (P = 3), then its max rate at 168 MHz with the step in half the period."""
    code = [Instruction(0x100, 2, "push", "{r4, r5, lr}"),       # 1 + 3 = 4
            Instruction(0x102, 4, "vldr", "s0, [r0]"),            # 2
            Instruction(0x106, 4, "vldr", "s1, [r0, #4]"),        # 2
            Instruction(0x10A, 4, "vdiv.f32", "s2, s0, s1"),      # 14
            Instruction(0x10E, 4, "vsqrt.f32", "s2, s2"),         # 14
            Instruction(0x112, 4, "vmla.f32", "s2, s0, s1"),      # 3
            Instruction(0x116, 2, "cmp", "r0, #0"),               # 1
            Instruction(0x118, 2, "bne.n", "11e"),                # taken: 1 + 3 = 4
            Instruction(0x11A, 2, "adds", "r0, #1"),              # (skipped)
            Instruction(0x11E, 2, "beq.n", "11a"),                # not taken: 1
            Instruction(0x120, 4, "ldr.w", "r3, [r0, #8]"),       # 2
            Instruction(0x124, 4, "mla", "r0, r1, r2, r3"),       # 2
            Instruction(0x128, 2, "pop", "{r4, r5, pc}")]         # 1 + 3 + P = 7 (returns: taken)
    by_address = {i.address: i for i in code}
    executed = [i.address for i in code if i.address != 0x11A] + [0x200]   # 0x200: after the return
    by_address[0x200] = Instruction(0x200, 2, "nop", "")                   # 1
    total, kinds = price(executed, by_address)
    assert total == 4 + 2 + 2 + 14 + 14 + 3 + 1 + 4 + 1 + 2 + 2 + 7 + 1 == 57
    assert kinds["fpu_divide"] == kinds["fpu_sqrt"] == 1 and sum(kinds.values()) == 13
    assert max_rate_hz(total, 168.0e6) == pytest.approx(0.5 * 168.0e6 / 57) == pytest.approx(1_473_684.2, rel=1e-7)


def test_without_the_toolchain_the_budget_says_so(monkeypatch):
    monkeypatch.setattr(qemu, "available", lambda: "qemu-system-arm")
    plan = resolve(api.load_study("case-a"))
    block = cycles.budget(plan.robot, "pd_gravity", plan.params["paper"]["pd_gravity"], 1e-4, 168.0e6)
    assert block["measured"] is False and block["reason"] == "not measured: qemu-system-arm not found"
    assert "cycles_per_step" not in block


@pytest.mark.skipif(bool(qemu.available()), reason=f"missing: {qemu.available()}")
def test_a_measured_step():
    """PD + gravity's float step on QEMU: every executed instruction priced (cycles at least one
    per instruction, at most the dearest price), no library call (its sin and cos are the
    generated C's own, inline: docs/elementary-functions.md), and the budget's load and max
    rate are the formula's; BFASMC-NN's two powf calls are counted as library calls."""
    plan = resolve(api.load_study("case-a"))
    block = cycles.budget(plan.robot, "pd_gravity", plan.params["paper"]["pd_gravity"], 1e-4, 168.0e6)
    n, c = block["instructions_per_step"], block["cycles_per_step"]
    assert block["measured"] and sum(block["instruction_kinds"].values()) == n
    assert n < c < 20 * n
    assert not [name for name, call in block["library_calls"].items() if call["calls"]]
    assert block["cpu_load"] == pytest.approx(c / 168.0e6 / 1e-4)
    assert block["max_rate_hz"] == pytest.approx(0.5 * 168.0e6 / c)
    nn = cycles.budget(plan.robot, "bfasmc_nn", plan.params["paper"]["bfasmc_nn"], 1e-4, 168.0e6)
    assert "powf" in nn["library_calls"] and nn["library_calls"]["powf"]["calls"] == 2
    assert not {"sinf", "cosf", "expf", "tanhf"} & set(nn["library_calls"])
