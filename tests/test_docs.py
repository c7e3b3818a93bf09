"""The user guide holds together: the README's first commands set up a machine, every relative link
resolves, and the gallery's captions stay one line."""

import re

from conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")


def test_readme_starts_with_the_two_setup_commands():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 160
    first = re.search(r"```sh\n(.*?)```", text, flags=re.S).group(1).splitlines()
    assert [line.split()[:2] for line in first[:2]] == [["make", "demo"], ["make", "test"]]
    assert "make test" in (ROOT / ".ci" / "run").read_text()


def test_every_relative_link_resolves():
    broken = []
    for page in PAGES:
        for target in LINK.findall(page.read_text()):
            if "://" in target or target.startswith("mailto:"):
                continue
            if not (page.parent / target).exists():
                broken.append(f"{page.relative_to(ROOT)} → {target}")
    assert not broken, broken


def test_gallery_captions_are_one_line():
    text = (ROOT / "docs" / "gallery.md").read_text()
    captions = re.findall(r"!\[[^\]]*\]\([^)]+\)\\\n(.+)", text)
    assert len(captions) == len(list((ROOT / "docs" / "gallery").iterdir()))  # every picture, once
    assert max(len(caption) for caption in captions) <= 200
