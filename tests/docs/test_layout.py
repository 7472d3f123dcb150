"""The shape of the docs (issue 40): sizes, one home for results, the notebook's index."""
import re

from tests.docs.test_paths import ROOT

# results.md: 30 KB until 25 Dec 2026, 31 since the chute-length answer of issue 37, 32 since
# its h_start (each time trimmed first, by 1.1 KB the last; every line left is a result with
# its tag)
LIMITS = {"README.md": 8 * 1024, "docs/results.md": 32 * 1024, "docs/shallow.md": 25 * 1024,
          "docs/grains.md": 25 * 1024, "docs/compare.md": 25 * 1024}


def test_sizes():
    sizes = {name: len((ROOT / name).read_bytes()) for name in LIMITS}
    assert {n: s for n, s in sizes.items() if s > LIMITS[n]} == {}


def test_results_keeps_the_slots_other_work_fills():
    text = (ROOT / "docs/results.md").read_text()
    for heading in ("Friction measured on an incline (issue 37)", "Against the experiments (issue 38)"):
        assert re.search(rf"^#+ {re.escape(heading)}$", text, re.M), heading


def test_the_notebook_index_lists_every_entry_and_nothing_else():
    notebook = ROOT / "docs/notebook"
    entries = {p.name for p in notebook.glob("*.md") if p.name != "README.md"}
    assert entries and all(re.fullmatch(r"\d{4}-\d{2}-\d{2}-[a-z0-9-]+\.md", n) for n in entries)
    linked = set(re.findall(r"\]\(([^)#]+\.md)\)", (notebook / "README.md").read_text())) - {"../results.md"}
    assert linked == entries
