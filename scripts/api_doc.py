"""Writes docs/api.md, the Python package's API page, from the installed
module's own docstrings and signatures (so the page says what the code says):

    python3 scripts/api_doc.py            # rewrite docs/api.md
    python3 scripts/api_doc.py --check    # exit 1 if docs/api.md is stale (tests/python runs this)
"""
import inspect
import sys
from pathlib import Path

import sph
import sph.cavity
import sph.cli
import sph.plot
import sph.sweep

PAGE = Path(__file__).resolve().parent.parent / "docs" / "api.md"


def public(mod):
    """The module's own public functions and classes (not what it imports)."""
    listed = getattr(mod, "__all__", None)
    names = listed or [n for n in vars(mod) if not n.startswith("_")]
    out = []
    for n in names:
        obj = getattr(mod, n)
        if not (inspect.isfunction(obj) or inspect.isclass(obj) or inspect.isbuiltin(obj)):
            continue
        # __all__ says what a package exports; otherwise only what the module defines
        if listed or getattr(obj, "__module__", None) == mod.__name__:
            out.append((n, obj))
    return out


def signature(obj):
    try:
        return str(inspect.signature(obj))
    except (TypeError, ValueError):
        return "(...)"


def entry(prefix, name, obj, level="###"):
    doc = inspect.cleandoc(obj.__doc__ or "")
    lines = [f"{level} `{prefix}{name}{signature(obj) if callable(obj) and not inspect.isclass(obj) else ''}`", ""]
    if doc:
        # verbatim: the docstrings are numpydoc and reST, not Markdown
        lines += ["```text", doc, "```", ""]
    if inspect.isclass(obj):
        for m, member in vars(obj).items():
            if m.startswith("_"):
                continue
            target = member.fget if isinstance(member, property) else member
            if not callable(target):
                continue
            mdoc = inspect.cleandoc(getattr(target, "__doc__", None) or "")
            sig = "" if isinstance(member, property) else signature(target)
            lines += [f"- `{name}.{m}{sig}`" + (f": {mdoc.splitlines()[0]}" if mdoc else "")]
        lines.append("")
    return lines


def render():
    out = ["# Python API", "",
           "Generated from the package's docstrings by `python3 scripts/api_doc.py`",
           "(tests/python checks that it is current). [usage.md](usage.md#python) shows",
           "them at work.", ""]
    for mod in (sph, sph.plot, sph.cavity, sph.sweep, sph.cli):
        out += [f"## `{mod.__name__}`", ""]
        first = inspect.cleandoc(mod.__doc__ or "").split("\n\n")[0]
        if first:
            out += ["```text", first, "```", ""]
        prefix = f"{mod.__name__}."
        for name, obj in public(mod):
            out += entry(prefix, name, obj)
    return "\n".join(out).rstrip("\n") + "\n"


if __name__ == "__main__":
    text = render()
    if "--check" in sys.argv:
        if not PAGE.exists() or PAGE.read_text() != text:
            print(f"{PAGE} is stale: run python3 scripts/api_doc.py")
            sys.exit(1)
    else:
        PAGE.write_text(text)
        print(PAGE)
