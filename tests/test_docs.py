"""The docs: every picture they show is in the repository and decodes; every page they link exists."""

from __future__ import annotations

import re
from pathlib import Path

import imageio.v3 as iio
import pytest

REPO = Path(__file__).resolve().parents[1]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]


def _links(page: Path, pattern: str) -> list[tuple[Path, str]]:
    return [(page, m) for m in re.findall(pattern, page.read_text(encoding="utf-8"))]


IMAGES = [x for p in PAGES for x in _links(p, r"!\[[^\]]*\]\(([^)\s]+)\)")]
LINKS = [x for p in PAGES for x in _links(p, r"(?<!!)\[[^\]]*\]\(([^)\s#]+\.md)(?:#[^)]*)?\)")]


def test_the_docs_show_pictures_and_link_pages():
    assert len(IMAGES) >= 10 and len(LINKS) >= 8


@pytest.mark.parametrize("page, target", IMAGES, ids=[f"{p.name}:{t}" for p, t in IMAGES])
def test_every_picture_is_there_and_decodes(page, target):
    path = (page.parent / target).resolve()
    assert path.is_file(), f"{page.name} shows {target}, which is not in the repository"
    image = iio.imread(path)
    assert image.ndim == 3 and min(image.shape[:2]) >= 64, f"{target}: {image.shape}"


@pytest.mark.parametrize("page, target", LINKS, ids=[f"{p.name}:{t}" for p, t in LINKS])
def test_every_linked_page_exists(page, target):
    assert (page.parent / target).resolve().is_file(), f"{page.name} links {target}, which does not exist"
