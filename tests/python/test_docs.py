"""The documentation's links: every relative link and image in README.md and
docs/*.md names a file that exists, and every #anchor a heading of it (the
GitHub and mdBook slug: lower case, punctuation dropped, spaces as hyphens),
and docs/SUMMARY.md lists every page of docs/."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def slugs(path: Path) -> set:
    out, fenced = set(), False
    for line in path.read_text().splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and (m := re.match(r"#+\s+(.*)", line)):
            out.add(re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-"))
    return out


def test_every_link_resolves():
    bad, n = [], 0
    for page in PAGES:
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)
        for target in LINK.findall(text):
            if re.match(r"[a-z]+://", target):
                continue
            n += 1
            path, _, anchor = target.partition("#")
            full = (page.parent / path).resolve() if path else page
            if not full.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target} (no such file)")
            elif anchor and full.suffix == ".md" and anchor not in slugs(full):
                bad.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert n > 50, n
    assert not bad, "\n".join(bad)


def test_the_summary_lists_every_page():
    summary = (ROOT / "docs" / "SUMMARY.md").read_text()
    listed = set(LINK.findall(summary))
    pages = {p.name for p in (ROOT / "docs").glob("*.md")} - {"SUMMARY.md"}
    assert pages <= listed, pages - listed


def test_the_api_page_is_current():
    # docs/api.md is generated from the installed module's docstrings.
    import subprocess
    import sys

    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "api_doc.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
