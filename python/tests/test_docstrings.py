"""Every public name of cvr is documented as numpydoc (issue 29: help(cvr.X) is the reference).

Walks cvr.__all__ and, for each class there, its public methods, class methods and properties:
each has a docstring; each that takes parameters has a "Parameters" section with an entry for
every parameter of its signature (a class: those of its constructor), each entry "name : type"
and, where the parameter has a default, the word "default" (or "optional") in that type line. A
keyword added to a signature without a line in its docstring fails here (rule D1 of this file).
"""
import inspect
import re

import pytest

import cvr

SECTION = re.compile(r"^([A-Z][A-Za-z ]+)\n-{3,}\s*$", re.M)


def sections(doc):
    """{title: body} of a numpydoc docstring."""
    doc = inspect.cleandoc(doc)
    found = list(SECTION.finditer(doc))
    out = {}
    for i, m in enumerate(found):
        end = found[i + 1].start() if i + 1 < len(found) else len(doc)
        out[m.group(1).strip()] = doc[m.end():end]
    return out


ENTRY = re.compile(r"^(\*{0,2}[A-Za-z_]\w*(?:, \*{0,2}[A-Za-z_]\w*)*)(?: : (.*))?$")


def entries(body):
    """{parameter name: its type text} of a Parameters section ("a, b : float, default 1" names two),
    and the unindented lines that are not entries (prose belongs in a Notes section)."""
    out, stray = {}, []
    for line in body.splitlines():
        if not line.strip() or line[0].isspace():
            continue
        m = ENTRY.match(line.rstrip())
        if not m:
            stray.append(line)
            continue
        for n in m.group(1).split(","):
            out[n.strip().lstrip("*")] = (m.group(2) or "").strip()
    return out, stray


def public_members(obj):
    """(qualified name, the object to check, the signature's owner) of cvr.__all__'s callables."""
    for name in cvr.__all__:
        x = getattr(cvr, name)
        if inspect.isclass(x):
            yield "cvr." + name, x, x
            for attr, v in vars(x).items():
                if attr.startswith("_"):
                    continue
                if isinstance(v, (classmethod, staticmethod)):
                    yield "cvr.%s.%s" % (name, attr), getattr(x, attr), getattr(x, attr)
                elif isinstance(v, property):
                    yield "cvr.%s.%s" % (name, attr), v, None
                elif inspect.isfunction(v):
                    yield "cvr.%s.%s" % (name, attr), v, v
        elif callable(x):
            yield "cvr." + name, x, x


def parameters(owner):
    """The parameters a caller passes (self and cls left out); a class: its constructor's."""
    if owner is None:
        return []
    try:
        sig = inspect.signature(owner)
    except (TypeError, ValueError):
        return []
    return [p for p in sig.parameters.values() if p.name not in ("self", "cls")]


CASES = list(public_members(cvr))


def test_the_walk_covers_the_api():
    names = {n for n, _, _ in CASES}
    for n in ("cvr.render", "cvr.Camera", "cvr.Grid.from_arrays", "cvr.Grid.xyz", "cvr.Grid.dims",
              "cvr.TransferFunction.from_colormap", "cvr.RenderResult", "cvr.RenderResult.save", "cvr.CvrError",
              "cvr.diff", "cvr.library_version"):
        assert n in names, n
    assert len(CASES) > 45


@pytest.mark.parametrize("name,obj,owner", CASES, ids=[c[0] for c in CASES])
def test_documented(name, obj, owner):
    doc = obj.__doc__ if not inspect.isclass(obj) else obj.__dict__.get("__doc__")
    if inspect.isclass(obj):  # its constructor's parameters: in the docstring of the class that defines it
        assert doc and doc.strip(), "%s has no docstring" % name
        definer = next(c for c in obj.__mro__ if "__init__" in vars(c))
        doc = definer.__dict__.get("__doc__")
    assert doc and doc.strip(), "%s has no docstring" % name
    params = parameters(owner)
    if not params:
        return
    secs = sections(doc)
    assert "Parameters" in secs, "%s takes %s but its docstring has no Parameters section" % (
        name, ", ".join(p.name for p in params))
    listed, stray = entries(secs["Parameters"])
    assert not stray, "%s: lines in Parameters that are no parameter (move them to Notes): %r" % (name, stray)
    for p in params:
        assert p.name in listed, "%s: parameter %r is not in its docstring's Parameters" % (name, p.name)
        kind = listed[p.name]
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        assert kind, "%s: parameter %r has no type (\"%s : TYPE\")" % (name, p.name, p.name)
        if p.default is not p.empty:
            assert "default" in kind or "optional" in kind, (
                "%s: parameter %r has a default (%r) its docstring does not give" % (name, p.name, p.default))
    extra = set(listed) - {p.name for p in params}
    assert not extra, "%s: the docstring lists %s, not in the signature" % (name, ", ".join(sorted(extra)))


def test_the_checker_catches_an_undocumented_keyword():
    def f(a, b=1):
        """Do.

        Parameters
        ----------
        a : int
            A.
        """
    listed, stray = entries(sections(f.__doc__)["Parameters"])
    assert "a" in listed and "b" not in listed and not stray
    listed, stray = entries("a : int\n    A.\nThe prose of a forgotten Notes heading, a, b.\n")
    assert list(listed) == ["a"] and len(stray) == 1


def test_help_renders():
    import pydoc
    text = pydoc.render_doc(cvr.Camera, renderer=pydoc.plaintext)
    assert "perspective" in text and "Parameters" in text
