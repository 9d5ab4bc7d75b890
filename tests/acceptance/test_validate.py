"""helidyn validate: the validation record is generated, complete and passing."""

import json

from helidyn.cli.main import main


def test_validate_writes_a_passing_record(tmp_path, capsys):
    code = main(["validate", "--quick", "--output", str(tmp_path)])
    out, err = capsys.readouterr()
    assert code == 0, out + err
    checks = json.loads((tmp_path / "validation.json").read_text())
    areas = {c["area"] for c in checks}
    assert {
        "main rotor (App. C)",
        "trim",
        "rigid body",
        "turbulence (MIL-F-8785)",
        "linear model (App. I)",
        "external reference",
    } <= areas
    assert all(c["passed"] for c in checks)
    md = (tmp_path / "validation.md").read_text()
    assert md.startswith("# helidyn") and md.count("| pass |") == len(checks)
