"""The registry's part of python/fastgym/_core.pyi is generated from crates/fastgym-py/src/registry.rs
by scripts/stubs.py (which scripts/lint runs with --check): the stub is up to date, and the
generator follows the registry, its marks included."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

import fastgym._core as core

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "stubs.py"


def _stubs():
    spec = importlib.util.spec_from_file_location("fastgym_stubs_script", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up by name
    spec.loader.exec_module(module)
    return module


def test_the_stub_is_what_the_registry_gives():
    run = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_every_registered_class_is_in_the_extension_and_the_stub():
    stubs = _stubs()
    entries = stubs.read_registry(stubs.REGISTRY.read_text())
    stub = stubs.STUB.read_text()
    for e in entries:
        assert isinstance(getattr(core, e.single), type) and isinstance(getattr(core, e.batch), type)
        assert f"class {e.single}(_GenericCore):" in stub and f"class {e.batch}(_GenericBatch): ..." in stub
        assert e.single in core.__all__ and e.batch in core.__all__
    assert {e.single for e in entries if "tabular" in e.marks} >= {"FrozenLakeCore", "BlackjackCore"}
    assert {e.single for e in entries if "starts" in e.marks} == {"BlackjackCore", "InfiniteVarianceCore"}


def test_a_new_registry_line_reaches_the_stub_with_its_marks():
    stubs = _stubs()
    registry = stubs.REGISTRY.read_text()
    line = '    #[tabular] fastgym_core::envs::taxi::TaxiEnv => TaxiCore "TaxiCore", TaxiBatch "TaxiBatch";\n'
    assert line in registry
    extra = '    #[tabular] #[starts]\n    fastgym_core::envs::x::XEnv => XCore "XCore", XBatch "XBatch";\n'
    entries = stubs.read_registry(registry.replace(line, line + extra))
    assert stubs.Entry("XCore", "XBatch", frozenset({"tabular", "starts"})) in entries
    out = stubs.render(stubs.STUB.read_text(), stubs.generated(entries))
    assert '    "XCore",\n    "XBatch",\n' in out
    assert "class XCore(_GenericCore):" in out and "-> XBatch: ..." in out
    starts = next(line for line in out.splitlines() if line.startswith("_StartsCore = "))
    assert starts == "_StartsCore = XCore | BlackjackCore | InfiniteVarianceCore"  # the registry's order
    # Without the env the stub loses it again.
    without = stubs.render(out, stubs.generated(stubs.read_registry(registry)))
    assert without == stubs.STUB.read_text()


def test_generic_and_multi_line_entries_are_read():
    """LunarLander's two entries register one generic core twice, one of them over two lines."""
    stubs = _stubs()
    body = (
        "registry! {\n"
        '    a::b::LEnv<false> => LCore "LCore", LBatch "LBatch";\n'
        "    #[tabular]\n"
        "    a::b::LEnv<true> =>\n"
        '        LcCore "LcCore", LcBatch "LcBatch";\n'
        "}\n"
    )
    assert stubs.read_registry(body) == [
        stubs.Entry("LCore", "LBatch", frozenset()),
        stubs.Entry("LcCore", "LcBatch", frozenset({"tabular"})),
    ]
    names = [e.single for e in stubs.read_registry(stubs.REGISTRY.read_text())]
    assert "LunarLanderCore" in names and "LunarLanderContinuousCore" in names
    # An entry the script cannot read is refused rather than left out of the stub.
    with pytest.raises(SystemExit, match=r"2 entries but 1 readable.*a::C<\(\)>"):
        stubs.read_registry(body.replace("a::b::LEnv<true>", "a::C<()>"))


def test_a_stub_without_the_markers_is_refused_by_name():
    stubs = _stubs()
    entries = stubs.read_registry(stubs.REGISTRY.read_text())
    with pytest.raises(SystemExit, match="no generated part 'classes'"):
        stubs.render(stubs.STUB.read_text().replace("(classes)", "(other)"), stubs.generated(entries))
    with pytest.raises(SystemExit, match="registered under other Python names"):
        stubs.read_registry('registry! {\n    a::B => BCore "Other", BBatch "BBatch";\n}\n')
