"""`cosim blocks` lists every registered block and shows each one."""

from __future__ import annotations

from click.testing import CliRunner

from cosim.blocks import all_blocks
from cosim.cli.main import main


def test_list_and_show_every_block():
    res = CliRunner().invoke(main, ["blocks"])
    assert res.exit_code == 0
    infos = all_blocks()
    assert len(infos) >= 25
    for info in infos:
        assert info.kind in res.output
        one = CliRunner().invoke(main, ["blocks", info.kind])
        assert one.exit_code == 0, (info.kind, one.output)
        assert one.output.startswith(f"{info.kind}: ")
        for p in info.params:
            assert f"  {p.name} (" in one.output


def test_ports_shown_for_defaults_and_unknown_block_exit_2():
    out = CliRunner().invoke(main, ["blocks", "sum"]).output
    assert "inputs (with the default parameters): u1[1], u2[1]" in out
    assert "outputs (with the default parameters): y[1]" in out
    res = CliRunner().invoke(main, ["blocks", "trigger.nope"])
    assert res.exit_code == 2 and "unknown block 'trigger.nope'" in res.output
