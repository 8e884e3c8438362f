"""Check every link of the built documentation site (target/book): each
relative href or src must name a file of the site, and its #fragment an id
in that page. A link that leaves the site (../README.md from a docs page)
must name a file of the repository. Exits 1 listing the broken links."""
import os
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

ROOT = Path(__file__).resolve().parents[1]
BOOK = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "book"
DOCS = ROOT / "docs"


class Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        for k, v in attrs:
            if k == "id" and v:
                self.ids.add(v)
            if k in ("href", "src") and v:
                self.links.append(v)


def parse(p: Path) -> Page:
    page = Page()
    page.feed(p.read_text(errors="replace"))
    return page


def main() -> int:
    book = BOOK.resolve()
    pages = {p.resolve(): parse(p) for p in book.rglob("*.html")}
    if not pages:
        print(f"{BOOK}: no pages (run mdbook build first)")
        return 1
    bad, n = [], 0
    for path, page in pages.items():
        for link in page.links:
            u = urlsplit(link)
            if u.scheme or u.netloc or link.startswith(("mailto:", "javascript:")):
                continue
            n += 1
            target = path if not u.path else (path.parent / unquote(u.path)).resolve()
            if not target.is_relative_to(book):
                # Outside the site: the repository file the docs page means
                # (a page at BOOK/x.html is docs/x.md).
                mine = (DOCS / os.path.relpath(target, book)).resolve()
                if not (mine.exists() or mine.with_suffix(".md").exists()):
                    bad.append(f"{path.relative_to(book)}: {link} (outside the site, and "
                               f"{mine} is not in the repository)")
                continue
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                bad.append(f"{path.relative_to(book)}: {link} (no such file)")
                continue
            if u.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else parse(target).ids
                if unquote(u.fragment) not in ids:
                    bad.append(f"{path.relative_to(book)}: {link} (no id {u.fragment!r})")
    for b in bad:
        print("broken link:", b)
    print(f"{len(pages)} pages, {n} relative links, {len(bad)} broken")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
