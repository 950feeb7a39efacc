"""Every equation and section the code and docs cite exists in docs/theory.md.

Comments, docstrings and guides cite "eq. 3.15b" and "theory §6.1"; a reader who clones the
repository must be able to follow them. This scans the sources and docs for citations and
checks them against the labels "(eq. N)" and the "§N" headings of docs/theory.md, and checks
that every markdown link into theory.md (file and #anchor) resolves.
Equations of Johnson's Contact Mechanics are cited as "Johnson eq. N" and are listed in
theory §9 under that spelling.
"""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
THEORY = ROOT / "docs" / "theory.md"
SCANNED = ("lifepredict", "fem", "surrogate", "docs", "benchmarks", "tests")
TOP_DOCS = ("README.md", "CONTRIBUTING.md")
NUM = r"\d+\.\d+[a-z]?"
CITATION = re.compile(rf"\beqs?\.\s+({NUM}(?:\s*(?:-|/|,|and)\s*{NUM})*)")
SECTION = re.compile(r"theory(?:\.md)?[,:]?\s*§\s*(\d+(?:\.\d+)*)")
LINK = re.compile(r"\]\(([^)\s]*theory\.md)(#[^)\s]*)?\)")


def source_files():
    for top in SCANNED:
        for ext in ("*.py", "*.md", "*.toml"):
            for p in (ROOT / top).rglob(ext):
                if p != THEORY and "__pycache__" not in p.parts and ".egg-info" not in str(p):
                    yield p
    for name in TOP_DOCS:
        if (ROOT / name).exists():
            yield ROOT / name


def expand(group: str) -> list[str]:
    """'4.1-4.6' -> 4.1 .. 4.6; '3.39, 3.41b' -> both; '2.36 and 3.16' -> both."""
    out = []
    for part in re.split(r"\s*(?:/|,|and)\s*", group):
        if "-" in part:
            lo, hi = (s.strip() for s in part.split("-"))
            (ma, mi), (mb, mj) = lo.split("."), hi.split(".")
            if ma == mb and mi.isdigit() and mj.isdigit():
                out += [f"{ma}.{k}" for k in range(int(mi), int(mj) + 1)]
                continue
            out += [lo, hi]
        else:
            out.append(part.strip())
    return out


def citations():
    """(file, number, cited_with_johnson) for every equation citation outside theory.md."""
    for p in source_files():
        text = p.read_text(encoding="utf-8", errors="replace")
        for m in CITATION.finditer(text):
            johnson = "Johnson" in text[max(0, m.start() - 45):m.start()]
            for n in expand(m.group(1)):
                yield p.relative_to(ROOT), n, johnson


def theory_text() -> str:
    return THEORY.read_text(encoding="utf-8")


def label_list(text: str) -> list[str]:
    """Labels are "(eq. N)" at the end of a displayed formula line (in-text references are not)."""
    return re.findall(rf"\(eq\. ({NUM})\)[ \t]*$", text, flags=re.M)


def own_labels(text: str) -> set[str]:
    return set(label_list(text))


def test_theory_labels_are_unique():
    # one equation, one label: a number shown twice would be ambiguous for a citation
    labels = label_list(theory_text())
    dupes = sorted({n for n in labels if labels.count(n) > 1})
    assert not dupes, f"equation labels used twice in docs/theory.md: {dupes}"
    assert len(labels) >= 50  # §1-§8 label every equation the method uses


def test_every_cited_equation_is_labelled_in_theory():
    text = theory_text()
    own = own_labels(text)
    johnson = set(re.findall(rf"Johnson eq\. ({NUM})", text))

    def found(n, is_johnson):
        # "eq. 3.6" (the pair) is found through its parts 3.6a / 3.6b
        if n in own or any(lab[:-1] == n and lab[-1].isalpha() for lab in own):
            return True
        return is_johnson and n in johnson

    missing = sorted({f"{f}: eq. {n}" for f, n, j in citations() if not found(n, j)})
    assert not missing, "cited but not labelled in docs/theory.md:\n" + "\n".join(missing)


def test_every_cited_section_exists_in_theory():
    text = theory_text()
    headings = set(re.findall(r"^#+ §(\d+(?:\.\d+)*)\s", text, flags=re.M))
    missing = []
    for p in source_files():
        for m in SECTION.finditer(p.read_text(encoding="utf-8", errors="replace")):
            if m.group(1).rstrip(".") not in headings:
                missing.append(f"{p.relative_to(ROOT)}: theory §{m.group(1)}")
    assert not missing, "cited sections missing in docs/theory.md:\n" + "\n".join(sorted(set(missing)))


def github_slug(heading: str) -> str:
    """GitHub's heading anchor: lower case, punctuation dropped, spaces to hyphens."""
    s = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return s.replace(" ", "-")


def test_links_into_theory_resolve():
    text = theory_text()
    anchors = set(re.findall(r'<a id="([^"]+)"></a>', text))
    anchors |= {github_slug(h) for h in re.findall(r"^#+ (.+)$", text, flags=re.M)}
    md = [ROOT / n for n in TOP_DOCS if (ROOT / n).exists()] + sorted((ROOT / "docs").glob("*.md"))
    bad, n_links = [], 0
    for p in md:
        for m in LINK.finditer(p.read_text(encoding="utf-8")):
            n_links += 1
            target = (p.parent / m.group(1)).resolve() if m.group(1) else p
            if target != THEORY.resolve():
                bad.append(f"{p.name}: {m.group(0)} (file)")
            elif m.group(2) and m.group(2)[1:] not in anchors:
                bad.append(f"{p.name}: {m.group(0)} (anchor)")
    # the theory page's own table of contents links by anchor only
    for frag in re.findall(r"\]\(#([^)\s]+)\)", text):
        n_links += 1
        if frag not in anchors:
            bad.append(f"theory.md: #{frag}")
    assert not bad, "broken links into docs/theory.md:\n" + "\n".join(bad)
    assert n_links > 0
