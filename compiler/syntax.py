"""Parse .gt text into the syntax tree, collecting every syntax error (recovery per declaration)."""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from compiler import ast
from compiler.diagnostics import Diagnostic

REPO_GRAMMAR = Path(__file__).resolve().parent.parent / "grammar" / "gt.lark"

TOP_LEVEL_KEYWORDS = (
    "domain", "extends", "import", "metaclass", "predicate", "init", "exclusive",
    "subtask", "allow", "forbid", "target", "translate", "task",
)
RESERVED = set(TOP_LEVEL_KEYWORDS) | {
    "pre", "post", "none", "not", "say", "goal", "critical", "action", "from", "data", "key",
}

TERMINAL_NAMES = {
    "NAME": "a name", "STRING": "a string", "LPAR": "'('", "RPAR": "')'", "LBRACE": "'{'",
    "RBRACE": "'}'", "COMMA": "','", "COLON": "':'", "SEMICOLON": "';'", "VBAR": "'|'",
    "ASSIGN": "'='", "EXTEND": "'+='", "EQUAL": "'='", "PLUS": "'+'", "STAR": "'*'", "NOT": "'not'",
    "EDGE_KIND": "'allow' or 'forbid'", "$END": "end of file", "__ANON_0": "'=>'", "__ANON_1": "'->'",
}


def grammar_text() -> str:
    """The .gt grammar: the repository's grammar/gt.lark in a checkout, the package data compiler/gt.lark in an
    installed wheel."""
    shipped = resources.files("compiler").joinpath("gt.lark")
    if shipped.is_file():
        return shipped.read_text(encoding="utf-8")
    if not REPO_GRAMMAR.is_file():
        raise FileNotFoundError("gt.lark grammar not found: neither the package's compiler/gt.lark nor grammar/gt.lark")
    return REPO_GRAMMAR.read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def parser() -> Lark:
    return Lark(
        grammar_text(),
        parser="lalr",
        propagate_positions=True,
        maybe_placeholders=True,
    )


def _describe_expected(names: set[str]) -> str:
    pretty = set()
    for n in names:
        if n in TERMINAL_NAMES:
            pretty.add(TERMINAL_NAMES[n])
        elif n.isupper() and len(n) > 1 and n.lower() in RESERVED:
            pretty.add(f"'{n.lower()}'")
        else:
            term = parser().get_terminal(n) if n in {t.name for t in parser().terminals} else None
            if term is not None and term.pattern.type == "str":
                pretty.add(f"'{term.pattern.value}'")
            else:
                pretty.add(n.lower())
    keywords = {f"'{k}'" for k in TOP_LEVEL_KEYWORDS} | {"'allow' or 'forbid'"}
    if len(pretty & keywords) >= 5:
        pretty = (pretty - keywords) | {"a new declaration (domain, metaclass, predicate, subtask, task, ...)"}
    return ", ".join(sorted(pretty))


@dataclass(frozen=True)
class LineIndex:
    """Offsets of every line start: line and column of any offset in O(log lines), built once in O(n)."""

    starts: tuple[int, ...]

    @classmethod
    def of(cls, text: str) -> LineIndex:
        return cls((0, *(m.end() for m in re.finditer("\n", text))))

    def line(self, offset: int) -> int:
        return bisect.bisect_right(self.starts, offset)

    def position(self, offset: int) -> tuple[int, int]:
        line = self.line(offset)
        return line, offset - self.starts[line - 1] + 1


def _end_position(chunk: str, first_line: int) -> tuple[int, int]:
    """Line and column just after the last non-blank character outside comments of a chunk that starts a line."""
    code = _COMMENT_OR_STRING.sub(lambda m: m.group() if m.group().startswith('"') else "", chunk)
    last = code.rstrip().split("\n")
    return first_line + max(len(last), 1) - 1, len(last[-1]) + 1


def _syntax_diagnostic(err: UnexpectedInput, path: str, text: str, index: LineIndex,
                       start: int = 0, chunk_end: int | None = None) -> Diagnostic:
    """The diagnostic of a parse error in text[start:chunk_end] (a chunk that starts a line; whole text if
    chunk_end is None): the error's positions are relative to the chunk."""
    end = len(text) if chunk_end is None else chunk_end
    first_line = index.line(start)
    line, col = max(err.line, 1) + first_line - 1, max(err.column, 1)
    eof_line, eof_col = _end_position(text[start:end], first_line)
    if isinstance(err, UnexpectedCharacters):
        pos = start + err.pos_in_stream
        ch = text[pos] if pos < len(text) else ""
        found = repr(ch)
        message = f"unexpected character {found}"
        expected = _describe_expected(set(err.allowed or ()))
        suggestion = ""
        if ch == '"':
            message = "unterminated string"
            suggestion = 'close the string with " on the same line'
        return Diagnostic("E002", message, ast.Span(path, line, col, line, col + 1), expected=expected,
                          found=found, suggestion=suggestion)
    if isinstance(err, UnexpectedEOF):
        line, col = eof_line, eof_col
        return Diagnostic("E001", "unexpected end of file", ast.Span(path, line, col),
                          expected=_describe_expected(set(err.expected)), found="end of file",
                          suggestion="a declaration is incomplete; check for a missing '}' or ')'")
    assert isinstance(err, UnexpectedToken)
    tok = err.token
    found = "end of file" if tok.type == "$END" else f"'{tok.value}'"
    expected = _describe_expected(set(err.expected))
    suggestion = ""
    if tok.type == "$END":
        line, col = eof_line, eof_col
        suggestion = "a declaration is incomplete; check for a missing '}' or ')'"
        if chunk_end is not None and text[chunk_end:chunk_end + 200].strip():
            nxt = text[chunk_end:chunk_end + 200].lstrip()
            found = f"the next declaration ('{nxt.split(None, 1)[0]}', line {index.line(chunk_end)})"
            return Diagnostic("E001", "unexpected end of declaration", ast.Span(path, line, col),
                              expected=expected, found=found, suggestion=suggestion)
    elif tok.type == "NAME" and tok.value.lower() in RESERVED and tok.value not in RESERVED:
        suggestion = f"keywords are lower case: '{tok.value.lower()}'"
    elif str(tok.value) in RESERVED and "NAME" in err.expected:
        suggestion = f"'{tok.value}' is a reserved word and cannot be used as a name"
    if not suggestion and "LPAR" in err.expected and tok.start_pos is not None:
        before = re.search(r"(\w+)\s*$", text[max(0, start + tok.start_pos - 80):start + tok.start_pos])
        if before and before.group(1) not in RESERVED:
            suggestion = (f"write '{before.group(1)}()': subtasks, tasks, translations and their steps take "
                          "parentheses even without parameters (only 'action' lines in a target may omit them)")
    width = max(len(str(tok.value)), 1) if tok.type != "$END" else 1
    return Diagnostic("E001", f"unexpected {found}", ast.Span(path, line, col, line, col + width),
                      expected=expected, found=found, suggestion=suggestion)


_COMMENT_OR_STRING = re.compile(r'"(?:\\.|[^"\\\n])*"|(?://|#)[^\n]*')


def _comments(text: str, index: LineIndex) -> tuple[ast.Comment, ...]:
    out = []
    for m in _COMMENT_OR_STRING.finditer(text):
        if m.group().startswith('"'):
            continue
        line, col = index.position(m.start())
        out.append(ast.Comment(m.group(), line, col))
    return tuple(out)


def _chunks(text: str) -> list[tuple[int, int]]:
    """Split at lines that start with a top-level keyword at brace depth 0 (for error recovery)."""
    starts, depth, offset = [], 0, 0
    kw = re.compile(r"\s*(" + "|".join(TOP_LEVEL_KEYWORDS) + r")\b")
    for raw in text.splitlines(keepends=True):
        if kw.match(raw) and (depth <= 0 or not raw[0].isspace()):
            starts.append(offset)
            depth = 0
        stripped = _COMMENT_OR_STRING.sub(lambda m: '""' if m.group().startswith('"') else "", raw)
        depth += stripped.count("{") - stripped.count("}")
        offset += len(raw)
    if not starts or starts[0] != 0:
        starts.insert(0, 0)
    bounds = [*starts, len(text)]
    return [(bounds[i], bounds[i + 1]) for i in range(len(bounds) - 1) if bounds[i] < bounds[i + 1]]


def parse_text(text: str, path: str) -> tuple[ast.SourceFile | None, list[Diagnostic]]:
    """Parse one file. Returns the syntax tree (None if any syntax error) and diagnostics.

    On a syntax error every top-level declaration is parsed on its own (error recovery), so all errors are
    reported at once; each chunk is parsed from its own slice of the text, so the work stays linear in size."""
    index = LineIndex.of(text)
    try:
        tree = parser().parse(text)
    except UnexpectedInput:
        diags: list[Diagnostic] = []
        for start, end in _chunks(text):
            try:
                chunk_tree = parser().parse(text[start:end])
            except UnexpectedInput as err:
                diags.append(_syntax_diagnostic(err, path, text, index, start, end))
                continue
            builder = _Builder(path, line_offset=index.line(start) - 1)
            for child in chunk_tree.children:
                builder.item(child)
            diags += builder.diagnostics
        if not diags:  # the whole failed but no chunk did: report the whole-file error
            try:
                parser().parse(text)
            except UnexpectedInput as err:
                diags.append(_syntax_diagnostic(err, path, text, index))
        return None, sorted(diags, key=lambda d: (d.span.line, d.span.column))
    builder = _Builder(path)
    decls = tuple(builder.item(child) for child in tree.children)
    if builder.diagnostics:
        return None, builder.diagnostics
    return ast.SourceFile(path, text, decls, _comments(text, index)), []


_ESCAPES = {"n": "\n", "t": "\t", '"': '"', "\\": "\\"}


class _Builder:
    """Parse tree -> syntax tree."""

    def __init__(self, path: str, line_offset: int = 0):
        self.path = path
        self.line_offset = line_offset  # lines before the parsed chunk (error recovery parses slices)
        self.diagnostics: list[Diagnostic] = []

    def span(self, node: Tree | Token) -> ast.Span:
        k = self.line_offset
        if isinstance(node, Token):
            return ast.Span(self.path, node.line + k, node.column, (node.end_line or node.line) + k,
                            node.end_column or node.column + len(node))
        meta = node.meta
        if getattr(meta, "empty", True):
            return ast.Span(self.path, 1 + k, 1)
        return ast.Span(self.path, meta.line + k, meta.column, meta.end_line + k, meta.end_column)

    def string(self, tok: Token | None) -> str:
        if tok is None:
            return ""
        raw, out, i = tok[1:-1], [], 0
        while i < len(raw):
            ch = raw[i]
            if ch != "\\":
                out.append(ch)
                i += 1
                continue
            nxt = raw[i + 1] if i + 1 < len(raw) else ""
            if nxt in _ESCAPES:
                out.append(_ESCAPES[nxt])
                i += 2
            elif nxt == "u" and re.match(r"[0-9a-fA-F]{4}", raw[i + 2:i + 6]):
                out.append(chr(int(raw[i + 2:i + 6], 16)))
                i += 6
            else:
                col = tok.column + 1 + i
                self.diagnostics.append(Diagnostic(
                    "E003", f"invalid escape '\\{nxt}' in string",
                    ast.Span(self.path, tok.line + self.line_offset, col, tok.line + self.line_offset, col + 2),
                    expected="one of \\n \\t \\\" \\\\ \\uXXXX", found=f"\\{nxt}",
                    suggestion="write a literal backslash as \\\\"))
                i += 2
        return "".join(out)

    def item(self, node: Tree) -> ast.Declaration:
        return getattr(self, node.data)(node)

    def domain_decl(self, n: Tree) -> ast.DomainDecl:
        name, desc = n.children
        return ast.DomainDecl(str(name), self.string(desc), self.span(name))

    def extends_decl(self, n: Tree) -> ast.IncludeDecl:
        return ast.IncludeDecl("extends", self.string(n.children[0]), self.span(n.children[0]))

    def import_decl(self, n: Tree) -> ast.IncludeDecl:
        return ast.IncludeDecl("import", self.string(n.children[0]), self.span(n.children[0]))

    def metaclass_decl(self, n: Tree) -> ast.MetaclassDecl:
        name, desc, source = n.children
        common = dict(name=str(name), description=self.string(desc), span=self.span(name))
        if source.data == "data_members":
            file_tok, key_tok = source.children
            return ast.MetaclassDecl(mode="data", members=(), data_file=self.string(file_tok),
                                     data_key=self.string(key_tok), **common)
        names = source.children[1].children
        return ast.MetaclassDecl(mode="inline" if source.data == "inline_members" else "extend",
                                 members=tuple(str(t) for t in names),
                                 member_spans=tuple(self.span(t) for t in names), **common)

    def predicate_decl(self, n: Tree) -> ast.PredicateDecl:
        name, params, gloss = n.children
        return ast.PredicateDecl(str(name), self.names(params), self.string(gloss), self.span(name))

    def names(self, params: Tree | None) -> tuple[str, ...]:
        if params is None:
            return ()
        return tuple(str(t) for t in params.children if t is not None)

    def init_decl(self, n: Tree) -> ast.InitDecl:
        return ast.InitDecl(tuple(self.literals(n)), self.span(n))  # `init none`: no literals

    def exclusive_decl(self, n: Tree) -> ast.ExclusiveDecl:
        *names, desc = n.children
        return ast.ExclusiveDecl(tuple(str(t) for t in names), self.string(desc), self.span(names[0]),
                                 tuple(self.span(t) for t in names))

    def param(self, n: Tree) -> ast.Param:
        name, *classes, default = n.children
        return ast.Param(str(name), tuple(str(c) for c in classes), self.span(name),
                         default=str(default) if default is not None else None,
                         class_spans=tuple(self.span(c) for c in classes),
                         default_span=self.span(default) if default is not None else None)

    def params(self, nodes: list) -> tuple[ast.Param, ...]:
        return tuple(self.param(p) for p in nodes if p is not None)

    def subtask_decl(self, n: Tree) -> ast.SubtaskDecl:
        name, *rest = n.children
        params = [c for c in rest if isinstance(c, Tree) and c.data == "param"]
        template = next((c for c in rest if isinstance(c, Token) and c.type == "STRING"), None)
        pre, post = [], []
        for clause in rest:
            if isinstance(clause, Tree) and clause.data in ("pre_clause", "post_clause"):
                (pre if clause.data == "pre_clause" else post).extend(self.literals(clause.children[0]))
        return ast.SubtaskDecl(str(name), self.params(params), self.string(template), tuple(pre), tuple(post),
                               self.span(name))

    def literals(self, n: Tree) -> list[ast.Literal]:
        return [self.literal(c) for c in n.children if isinstance(c, Tree)]

    def literal(self, n: Tree) -> ast.Literal:
        neg, name, args = n.children
        terms = self.terms(args)
        first, last = self.span(neg if neg is not None else name), self.span(args if args is not None else name)
        span = ast.Span(self.path, first.line, first.column, last.end_line, last.end_column)
        return ast.Literal(str(name), terms, neg is None, span, has_parens=args is not None)

    def terms(self, args: Tree | None) -> tuple[ast.Term, ...]:
        if args is None:
            return ()
        out = []
        for t in args.children:
            if t is None:
                continue
            if t.data == "derived_term":
                base, suffix = t.children
                out.append(ast.Term(str(base), self.span(base), suffix=self.string(suffix)))
            else:
                out.append(ast.Term(str(t.children[0]), self.span(t.children[0])))
        return tuple(out)

    def edge_rule(self, n: Tree) -> ast.EdgeRule:
        kind, src, dst, reason = n.children
        return ast.EdgeRule(str(kind), str(src), str(dst), self.string(reason), self.span(kind),
                            self.span(src), self.span(dst))

    def target_decl(self, n: Tree) -> ast.TargetDecl:
        name, desc, *actions = n.children
        return ast.TargetDecl(str(name), self.string(desc), tuple(self.action_decl(a) for a in actions),
                              self.span(name))

    def action_decl(self, n: Tree) -> ast.ActionDecl:
        name, params, desc = n.children
        return ast.ActionDecl(str(name), self.names(params), self.string(desc), self.span(name))

    def translate_decl(self, n: Tree) -> ast.TranslateDecl:
        name, *translations = n.children
        return ast.TranslateDecl(str(name), tuple(self.translation(t) for t in translations), self.span(name))

    def translation(self, n: Tree) -> ast.Translation:
        name, params, *steps = n.children
        return ast.Translation(str(name), self.names(params), tuple(self.step(s) for s in steps), self.span(name))

    def step(self, n: Tree) -> ast.Call:
        name, args = n.children
        return ast.Call(str(name), self.terms(args), self.span(name))

    def task_decl(self, n: Tree) -> ast.TaskDecl:
        name, *rest = n.children
        params = [c for c in rest if isinstance(c, Tree) and c.data == "param"]
        desc = next((c for c in rest if isinstance(c, Token) and c.type == "STRING"), None)
        say, say_spans, goal, critical = [], [], [], []
        for clause in rest:
            if not isinstance(clause, Tree):
                continue
            if clause.data == "say_clause":
                say += [self.string(s) for s in clause.children]
                say_spans += [self.span(s) for s in clause.children]
            elif clause.data == "goal_clause":
                for item in clause.children:
                    lit, count = self.literal(item.children[0]), item.children[1]
                    if count is not None:
                        lit = ast.Literal(lit.predicate, lit.args, lit.positive, lit.span, lit.has_parens, int(count))
                    goal.append(lit)
            elif clause.data == "critical_clause":
                critical += [self.step(c) for c in clause.children]
        return ast.TaskDecl(str(name), self.params(params), self.string(desc), tuple(say), tuple(goal),
                            tuple(critical), self.span(name), tuple(say_spans))
