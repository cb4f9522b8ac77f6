"""docs/scenarios.md is what the generator prints from the validator's schema."""

from auvsim.experiments import schema as sc
from auvsim.experiments.scenario_docs import DOC_PATH, main, render
from auvsim.experiments.scenarios import RULES, SCHEMA


def test_the_committed_docs_are_what_the_generator_prints():
    assert DOC_PATH.read_text() == render(), (
        "docs/scenarios.md is stale: run python -m auvsim.experiments.scenario_docs"
    )


def sections(text: str) -> dict[str, str]:
    """Each '## ' section's text, by its heading."""
    out, title = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            title = line[3:]
            out[title] = ""
        elif title is not None:
            out[title] += line + "\n"
    return out


def test_every_key_and_rule_is_in_its_tables_section():
    docs = sections(render())
    for entry in SCHEMA:
        title = "Top level" if not entry.path else f"[{entry.path}]"
        tables = entry.tables if isinstance(entry, sc.Variants) else (entry,)
        for table in tables:
            for f in table.fields:
                row = f"| `{f.key}` | {f.kind} | {f.unit} | {f.default_shown()} | "
                assert row in docs[title], (title, f.key)
        for path, text in RULES:
            if path == entry.path:
                assert " ".join(text.split()) in docs[title]
    assert '### [analysis] with kind = "path"' in docs["[analysis]"]
    assert (
        "| `tau_s` | number | s | 60 | a number in [1, 1e+06] s |" in docs["[current.gauss_markov]"]
    )


def test_check_mode_reports_a_stale_file(tmp_path):
    out = tmp_path / "scenarios.md"
    assert main(["--check", "--out", str(out)]) == 1  # missing
    out.write_text(render() + "edited by hand\n")
    assert main(["--check", "--out", str(out)]) == 1
    assert main(["--out", str(out)]) == 0
    assert main(["--check", "--out", str(out)]) == 0
    assert out.read_text() == render()
