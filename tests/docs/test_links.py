"""Every relative link and image of the project's Markdown pages points at a file of the
repository (a figure renamed or removed is caught here, not by a reader)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = sorted([ROOT / "README.md", ROOT / "bench" / "README.md", *(ROOT / "docs").glob("*.md")])
LINK = re.compile(r"\]\(([^)\s]+)\)")


def relative_links(text: str) -> list[str]:
    """The link targets of ``text`` that name a path: no URL, no bare anchor, anchor cut."""
    out = []
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        out.append(target.split("#", 1)[0])
    return out


def test_the_link_reader_keeps_paths_and_drops_urls_and_anchors():
    text = "[a](docs/x.md#sec) ![f](results/f.png) [u](https://x.org/y) [s](#top) [m](mailto:a@b)"
    assert relative_links(text) == ["docs/x.md", "results/f.png"]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_of_the_page_exists(page):
    missing = [t for t in relative_links(page.read_text()) if not (page.parent / t).exists()]
    assert not missing, f"{page.relative_to(ROOT)} links to missing files: {missing}"
