"""docs/check_site.py finds the reST markup that a built page shows raw, and nothing in clean pages."""

from __future__ import annotations

import importlib.util

import pytest

from tests.conftest import ROOT

_spec = importlib.util.spec_from_file_location("check_site", ROOT / "docs" / "check_site.py")
assert _spec is not None and _spec.loader is not None
check_site = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(check_site)

# What mkdocstrings renders from the docstring ":func:`~redik.step` takes one step."
RAW_ROLE = "<p>Then\n:func:<code>~redik.step</code> takes one step.</p>"
CLEAN = (
    '<p>Then <a class="autorefs autorefs-internal" href="#redik.step"><code>step</code></a> takes one step,'
    ' with <code>pinocchio::Data::oMf</code> and <span class="arithmatex">\\(dq_P\\)</span>:</p>\n'
    '<div class="arithmatex">\\[dq = dq_P + dq_N\\]</div>\n<pre><code>namespace a::\n</code></pre>'
)


def test_a_raw_role_is_found_with_its_line() -> None:
    assert check_site.find_raw_markup(RAW_ROLE) == [
        check_site.Finding(2, "role", ":func:~redik.step takes one step.")
    ]


@pytest.mark.parametrize(
    ("html", "kind"),
    [
        ("<p>the step\n.. math:: dq = dq_P + dq_N</p>", "directive"),
        ("<p>.. note::</p>", "directive"),
        ("<p>it is <code>[`step`][redik.step]</code></p>", "cross-reference"),
        ("<p>[<code>step</code>][redik.nope]</p>", "cross-reference"),
        ("<p>$$ dq = 0 $$</p>", "display math"),
        ("<p>the one door::</p>", "literal block"),
        ("<p>:class:<code>Stack</code></p>", "role"),
        ("<p><code>:meth:`Stack.step &lt;redik.Stack.step&gt;`</code></p>", "role"),
        ("<li>inside <span>:math:</span><code>d_s</code></li>", "role"),
    ],
)
def test_each_kind_of_raw_markup_is_found(html: str, kind: str) -> None:
    assert [finding.kind for finding in check_site.find_raw_markup(html)] == [kind]


def test_clean_markup_and_scripts_are_not_findings() -> None:
    hidden = "<script>var a = ':func:`x`';</script><style>.a::before {}</style>"
    assert check_site.find_raw_markup(CLEAN + hidden) == []


def test_the_site_check_names_each_page_and_fails(tmp_path, capsys) -> None:
    (tmp_path / "api").mkdir()
    (tmp_path / "api" / "index.html").write_text(RAW_ROLE)
    (tmp_path / "index.html").write_text(CLEAN)
    assert check_site.main([str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "api/index.html:2: role: :func:~redik.step takes one step." in out
    assert "1 line(s) of raw markup in 1 page(s)" in out
    (tmp_path / "api" / "index.html").write_text(CLEAN)
    assert check_site.main([str(tmp_path)]) == 0
    assert check_site.main([str(tmp_path / "missing")]) == 2
