"""Hypothesis strategies for random, semantically valid .gt domains (as token lists) and their layout;
helpers that read a text's comments and tokens."""

from __future__ import annotations

from hypothesis import strategies as st

from compiler.fmt import _parser, _tokens
from compiler.syntax import _COMMENT_OR_STRING

MEMBERS = ("Apple", "Knife", "Bowl", "Table", "Lamp", "Mug")
SEPARATORS = (" ", " ", " ", "  ", "\n", "\n  ", " // a note\n", "\n# hash note\n", "\t", "\n\n")


@st.composite
def literal_tokens(draw, params: list[str], predicates: dict[str, int], members: list[str]) -> tuple[list[str], tuple]:
    """One literal: its tokens and its (predicate, args) atom for contradiction checks."""
    name = draw(st.sampled_from(sorted(predicates)))
    args = []
    for _ in range(predicates[name]):
        kind = draw(st.sampled_from(["param", "param", "const", "derived"] if params else ["const"]))
        if kind == "param":
            args.append([draw(st.sampled_from(params))])
        elif kind == "derived":
            args.append([draw(st.sampled_from(params)), "+", '"Sliced"'])
        else:
            args.append([draw(st.sampled_from(members))])
    toks = [] if draw(st.booleans()) else ["not"]
    toks.append(name)
    if args:
        toks.append("(")
        for i, a in enumerate(args):
            toks += ([","] if i else []) + a
        toks.append(")")
    return toks, (name, tuple(" ".join(a) for a in args))


@st.composite
def literal_list(draw, params, predicates, members, min_size: int) -> list[str]:
    lits = draw(st.lists(literal_tokens(params, predicates, members), min_size=min_size, max_size=3))
    seen: dict[tuple, bool] = {}
    toks: list[str] = []
    for lit, atom in lits:
        positive = lit[0] != "not"
        if seen.setdefault(atom, positive) != positive:
            continue  # would be a contradiction (E601/E602): drop it
        toks += ([","] if toks else []) + lit
    return toks or ["none"]


@st.composite
def domain_tokens(draw, max_subtasks: int = 6) -> list[str]:
    """A small domain that compiles without errors: meta-classes, predicates, subtasks, overrides."""
    toks = ["domain", "random", '"a generated domain"']
    n_classes = draw(st.integers(2, 3))
    classes = [f"c{i}" for i in range(n_classes)]
    members: set[str] = set()
    for c in classes:
        ms = draw(st.lists(st.sampled_from(MEMBERS), min_size=1, max_size=3, unique=True))
        members |= set(ms)
        toks += ["metaclass", c, "="] + [t for i, m in enumerate(ms) for t in ([","] if i else []) + [m]]
    member_list = sorted(members)
    predicates = {"free": 0, "has": 1, "at": 1, "in": 2}
    for name, arity in predicates.items():
        params = [f"x{i}" for i in range(arity)]
        toks += ["predicate", name] + (["("] + [t for i, p in enumerate(params) for t in ([","] if i else []) + [p]]
                                       + [")"] if arity else []) + [f'"{name} \\"glossed\\" é"']
    if draw(st.booleans()):
        toks += ["exclusive", "free", ",", "has", '"one hand"']
    if draw(st.booleans()):
        toks += ["init", "free"]
    names = [f"S{i}" for i in range(draw(st.integers(2, max_subtasks)))]
    for name in names:
        n_params = draw(st.integers(0, 2))
        params = [f"p{i}" for i in range(n_params)]
        toks += ["subtask", name, "("]
        for i, p in enumerate(params):
            union = draw(st.lists(st.sampled_from(classes), min_size=1, max_size=2, unique=True))
            alternatives = [t for j, c in enumerate(union) for t in (["|"] if j else []) + [c]]
            toks += ([","] if i else []) + [p, ":", *alternatives]
        toks += [")", '"do {' + params[0] + '}"' if params else '"do it"', "{"]
        toks += ["pre", *draw(literal_list(params, predicates, member_list, 0))]
        toks += ["post", *draw(literal_list(params, predicates, member_list, 1))]
        toks += ["}"]
    toks += ["subtask", "Begin", "(", ")", '"begin"', "{", "pre", "none", "post", "free", "}"]  # a start (E405)
    for _ in range(draw(st.integers(0, 2))):
        kind = draw(st.sampled_from(["allow", "forbid"]))
        toks += [kind, draw(st.sampled_from([*names, "*"])), "->", draw(st.sampled_from([*names, "*"]))]
    return toks


def render(tokens: list[str], seps: list[str] | None = None) -> str:
    """Join tokens; `seps` (cycled) gives the whitespace/comments between them, one space by default."""
    if not seps:
        return " ".join(tokens) + "\n"
    return "".join(t + seps[i % len(seps)] for i, t in enumerate(tokens)) + "\n"


layouts = st.lists(st.sampled_from(SEPARATORS), min_size=1, max_size=12)


def comments(text: str) -> list[str]:
    return [m.group().rstrip() for m in _COMMENT_OR_STRING.finditer(text) if not m.group().startswith('"')]


def token_values(text: str) -> list[tuple[str, str]]:
    return [(t.type, str(t)) for t in _tokens(_parser().parse(text))]
