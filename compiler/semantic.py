"""Semantic checks and lowering: merged syntax trees -> diagnostics and the domain IR."""

from __future__ import annotations

import hashlib
import re
import string
from collections import deque
from dataclasses import dataclass, field

from compiler import ast
from compiler.diagnostics import Diagnostic, Related, did_you_mean
from compiler.loader import Program
from compiler.taskgraph import Universe, build_edges, start_nodes
from compiler.version import COMPILER_VERSION
from gtdomain import ir


@dataclass
class Scope:
    """Everything declared across the root and its includes, with where it was declared."""

    domain: ast.DomainDecl | None = None
    description: str = ""
    metaclasses: dict[str, list[str]] = field(default_factory=dict)
    metaclass_decl: dict[str, ast.MetaclassDecl] = field(default_factory=dict)
    predicates: dict[str, ast.PredicateDecl] = field(default_factory=dict)
    init: list[ast.Literal] = field(default_factory=list)
    init_declared: bool = False  # an 'init' line, if only 'init none' (the start state comes from the environment)
    exclusive: list[ast.ExclusiveDecl] = field(default_factory=list)
    subtasks: dict[str, ast.SubtaskDecl] = field(default_factory=dict)
    rules: list[ast.EdgeRule] = field(default_factory=list)
    targets: dict[str, dict[str, ast.ActionDecl]] = field(default_factory=dict)
    target_desc: dict[str, str] = field(default_factory=dict)
    translations: dict[str, dict[str, ast.Translation]] = field(default_factory=dict)
    translate_spans: list[tuple[str, ast.Span]] = field(default_factory=list)
    tasks: dict[str, ast.TaskDecl] = field(default_factory=dict)
    unloaded: set[str] = field(default_factory=set)  # meta-classes whose data file failed (already reported)


class Analyzer:
    def __init__(self, program: Program):
        self.program = program
        self.diags: list[Diagnostic] = []
        self.scope = Scope()
        self._members: set[str] | None = None

    def report(self, code: str, message: str, span: ast.Span, related: tuple[Related, ...] = (), **kw: str) -> None:
        """One diagnostic; its severity is its code's (compiler.diagnostics.SEVERITY)."""
        self.diags.append(Diagnostic(code, message, span, related=related, **kw))

    # ---- collection -------------------------------------------------------------------------
    def collect(self) -> None:
        sc = self.scope
        for unit in self.program.units:
            is_root = unit.role == "root"
            domains = [d for d in unit.source.declarations if isinstance(d, ast.DomainDecl)]
            if is_root and not domains:
                self.report("E004", "missing domain declaration", ast.Span(unit.source.path, 1, 1),
                            expected='domain NAME "description" at the top of the file', found="no 'domain' line",
                            suggestion='add: domain my_domain "What this domain is about"')
            for extra in domains[1:]:
                self.report("E004", f"second domain declaration '{extra.name}'", extra.span,
                            expected="exactly one 'domain' per file", found=f"domain {extra.name}",
                            suggestion=f"this file already declares domain '{domains[0].name}'")
            if is_root and domains:
                sc.domain, sc.description = domains[0], domains[0].description
            for decl in unit.source.declarations:
                if isinstance(decl, ast.TaskDecl) and unit.role == "import":
                    continue
                self._collect(decl)

    def _dup(self, kind: str, name: str, span: ast.Span, first: ast.Span) -> None:
        self.report("E105", f"duplicate {kind} '{name}'", span, expected=f"a {kind} name declared once",
                    found=f"'{name}', first declared at {first.file}:{first.line}:{first.column}",
                    suggestion="rename it or remove one of the two declarations",
                    related=(Related("first declared here", first),))

    def _collect(self, decl: ast.Declaration) -> None:
        sc = self.scope
        if isinstance(decl, ast.MetaclassDecl):
            if decl.mode == "extend":
                if decl.name not in sc.metaclasses:
                    self.report("E101", f"'+=' extends undefined meta-class '{decl.name}'", decl.span,
                                expected="a meta-class declared earlier or in a base domain", found=decl.name,
                                suggestion=did_you_mean(decl.name, sc.metaclasses) or "declare it with '='")
                    return
                sc.metaclasses[decl.name] += [m for m in decl.members if m not in sc.metaclasses[decl.name]]
                return
            if decl.name in sc.metaclasses:
                self._dup("meta-class", decl.name, decl.span, sc.metaclass_decl[decl.name].span)
                return
            if decl.mode == "data":
                members = self.program.data_members.get((decl.span.file, decl.name, decl.data_file))
                if members is None:  # the loader reported why; declare it so uses do not cascade
                    sc.metaclasses[decl.name], sc.metaclass_decl[decl.name] = [], decl
                    sc.unloaded.add(decl.name)
                    return
            else:
                members = decl.members
            seen: dict[str, ast.Span] = {}
            for m, sp in zip(decl.members, decl.member_spans, strict=False):
                if m in seen:
                    self.report("E105", f"member '{m}' listed twice in meta-class '{decl.name}'", sp,
                                related=(Related("first listed here", seen[m]),))
                seen.setdefault(m, sp)
            sc.metaclasses[decl.name] = list(dict.fromkeys(members))
            sc.metaclass_decl[decl.name] = decl
            if not members:
                self.report("E205", f"meta-class '{decl.name}' has no members", decl.span,
                            expected="at least one member", found="an empty list")
        elif isinstance(decl, ast.PredicateDecl):
            if decl.name in sc.predicates:
                self._dup("predicate", decl.name, decl.span, sc.predicates[decl.name].span)
            else:
                sc.predicates[decl.name] = decl
        elif isinstance(decl, ast.InitDecl):
            sc.init += decl.literals
            sc.init_declared = True
        elif isinstance(decl, ast.ExclusiveDecl):
            sc.exclusive.append(decl)
        elif isinstance(decl, ast.SubtaskDecl):
            if decl.name in sc.subtasks:
                self._dup("subtask", decl.name, decl.span, sc.subtasks[decl.name].span)
            else:
                sc.subtasks[decl.name] = decl
        elif isinstance(decl, ast.EdgeRule):
            sc.rules.append(decl)
        elif isinstance(decl, ast.TargetDecl):
            actions = sc.targets.setdefault(decl.name, {})
            sc.target_desc.setdefault(decl.name, decl.description)
            for a in decl.actions:
                if a.name in actions:
                    self._dup(f"action of target '{decl.name}'", a.name, a.span, actions[a.name].span)
                else:
                    actions[a.name] = a
        elif isinstance(decl, ast.TranslateDecl):
            sc.translate_spans.append((decl.target, decl.span))
            table = sc.translations.setdefault(decl.target, {})
            for t in decl.translations:
                if t.subtask in table:
                    self._dup(f"translation to '{decl.target}' of", t.subtask, t.span, table[t.subtask].span)
                else:
                    table[t.subtask] = t
        elif isinstance(decl, ast.TaskDecl):
            if decl.name in sc.tasks:
                self._dup("task", decl.name, decl.span, sc.tasks[decl.name].span)
            else:
                sc.tasks[decl.name] = decl

    # ---- checks -----------------------------------------------------------------------------
    def all_members(self) -> set[str]:
        """Every member of every meta-class (computed once, after collection)."""
        if self._members is None:
            self._members = {m for ms in self.scope.metaclasses.values() for m in ms}
        return self._members

    def check_params(self, params: tuple[ast.Param, ...], owner: str) -> None:
        seen: set[str] = set()
        for prm in params:
            if prm.name in seen:
                self.report("E106", f"duplicate parameter '{prm.name}' in {owner}", prm.span)
            seen.add(prm.name)
            for cls, sp in zip(prm.classes, prm.class_spans, strict=False):
                if cls not in self.scope.metaclasses:
                    self.report("E101", f"undefined meta-class '{cls}'", sp,
                                expected="one of: " + ", ".join(sorted(self.scope.metaclasses)), found=cls,
                                suggestion=did_you_mean(cls, self.scope.metaclasses))
            known = all(c in self.scope.metaclasses and c not in self.scope.unloaded for c in prm.classes)
            if prm.default is not None and known:
                members = {m for c in prm.classes for m in self.scope.metaclasses[c]}
                if prm.default not in members:
                    self.report("E203", f"default '{prm.default}' of '{prm.name}' is not a member of "
                                f"{'|'.join(prm.classes)}", prm.default_span or prm.span,
                                expected=f"a member of {'|'.join(prm.classes)}", found=prm.default,
                                suggestion=did_you_mean(prm.default, members))

    def check_literal(self, lit: ast.Literal, params: dict[str, ast.Param], where: str, effect: bool = False) -> None:
        """`effect`: the literal is an effect, so a negative one may name `_` (`not in(o, _)`: o is in nothing)."""
        pred = self.scope.predicates.get(lit.predicate)
        if pred is None:
            sig = f"({', '.join(chr(120 + i) for i in range(len(lit.args)))})" if lit.args else ""
            self.report("E102", f"undefined predicate '{lit.predicate}' in {where}", lit.span,
                        expected="a declared predicate", found=lit.predicate,
                        suggestion=did_you_mean(lit.predicate, self.scope.predicates)
                        or f"declare it: predicate {lit.predicate}{sig}")
        elif len(pred.params) != len(lit.args):
            self.report("E201", f"predicate '{lit.predicate}' takes {len(pred.params)} argument(s), "
                        f"{len(lit.args)} given in {where}", lit.span,
                        expected=f"{lit.predicate}({', '.join(pred.params)})",
                        found=f"{lit.predicate}({', '.join(t.text() for t in lit.args)})")
        for term in lit.args:
            self.check_term(term, params, where, wildcard=effect and not lit.positive)

    def check_term(self, term: ast.Term, params: dict[str, ast.Param], where: str, wildcard: bool = False) -> None:
        if term.is_wildcard:
            if not wildcard:
                self.report("E104", f"'_' is only allowed in critical subtasks and negative effects, not in {where}",
                            term.span, expected="a parameter or a meta-class member", found="_",
                            suggestion="'_' may stand in 'critical' steps and in 'not' effects (not in(o, _))")
            return
        if term.suffix and term.name not in params:
            self.report("E104", f"derived name '{term.text()}' needs a parameter before '+'", term.span,
                        expected="one of the parameters: " + ", ".join(params), found=term.name)
            return
        if term.name in params or term.suffix:
            return
        if term.name not in self.all_members() and not self.scope.unloaded:
            self.report("E104", f"'{term.name}' is neither a parameter nor a meta-class member in {where}", term.span,
                        expected="a parameter (" + ", ".join(params) + ") or a member of a meta-class" if params
                        else "a member of a meta-class", found=term.name,
                        suggestion=did_you_mean(term.name, [*params, *self.all_members()]))

    def check_template(self, template: str, params: dict[str, ast.Param], span: ast.Span, owner: str) -> None:
        try:
            fields = [f for _, f, _, _ in string.Formatter().parse(template) if f is not None]
        except ValueError as err:
            self.report("E403", f"malformed template in {owner}: {err}", span)
            return
        for f in fields:
            name = f.split()[-1] if f.split() else f
            if name not in params:
                self.report("E403", f"placeholder '{{{f}}}' in {owner} names no parameter", span,
                            expected="{" + "}, {".join(params) + "}" if params else "no placeholders",
                            found="{" + f + "}", suggestion=did_you_mean(name, params))

    def check_contradictions(self, sub: ast.SubtaskDecl) -> None:
        for lits, code, what in ((sub.pre, "E601", "preconditions"), (sub.post, "E602", "effects")):
            seen: dict[tuple, ast.Literal] = {}
            for lit in lits:
                key = (lit.predicate, tuple(t.text() for t in lit.args))
                other = seen.get(key)
                if other is not None and other.positive != lit.positive:
                    self.report(code, f"contradictory {what} of '{sub.name}': "
                                f"{'' if other.positive else 'not '}{lit.predicate} and its negation", lit.span,
                                expected=f"{what} that can hold together",
                                found=f"{ast_text(lit)} both asserted and denied")
                seen[key] = lit

    def check_subtasks(self) -> None:
        for sub in self.scope.subtasks.values():
            self.check_params(sub.params, f"subtask '{sub.name}'")
            params = {p.name: p for p in sub.params}
            for lit in sub.pre:
                self.check_literal(lit, params, f"the preconditions of '{sub.name}'")
            for lit in sub.post:
                self.check_literal(lit, params, f"the effects of '{sub.name}'", effect=True)
            self.check_template(sub.template, params, sub.span, f"subtask '{sub.name}'")
            self.check_contradictions(sub)
        for lit in self.scope.init:
            self.check_literal(lit, {}, "init")
        for group in self.scope.exclusive:
            for name, sp in zip(group.predicates, group.predicate_spans, strict=False):
                if name not in self.scope.predicates:
                    self.report("E102", f"undefined predicate '{name}' in exclusive group", sp,
                                expected="a declared predicate", found=name,
                                suggestion=did_you_mean(name, self.scope.predicates))

    def check_rules(self) -> None:
        for rule in self.scope.rules:
            for name, sp in ((rule.source, rule.source_span), (rule.target, rule.target_span)):
                if name != "*" and name not in self.scope.subtasks:
                    self.report("E103", f"{rule.kind} names undefined subtask '{name}'", sp or rule.span,
                                expected="a declared subtask or '*'", found=name,
                                suggestion=did_you_mean(name, self.scope.subtasks))

    def check_translations(self) -> None:
        sc = self.scope
        for target, span in sc.translate_spans:
            if target not in sc.targets:
                self.report("E301", f"unknown translation target '{target}'", span,
                            expected="a target declared with 'target NAME { action ... }'"
                            + (": " + ", ".join(sorted(sc.targets)) if sc.targets else ""), found=target,
                            suggestion=did_you_mean(target, sc.targets))
        for target, table in sc.translations.items():
            actions = sc.targets.get(target)
            for tr in table.values():
                sub = sc.subtasks.get(tr.subtask)
                if sub is None:
                    self.report("E103", f"translation of undefined subtask '{tr.subtask}'", tr.span,
                                expected="a declared subtask", found=tr.subtask,
                                suggestion=did_you_mean(tr.subtask, sc.subtasks))
                elif len(sub.params) != len(tr.params):
                    self.report("E304", f"translation of '{tr.subtask}' names {len(tr.params)} parameter(s), "
                                f"the subtask has {len(sub.params)}", tr.span,
                                expected=f"{sub.name}({', '.join(p.name for p in sub.params)})",
                                found=f"{tr.subtask}({', '.join(tr.params)})")
                local = {n: ast.Param(n, (), tr.span) for n in tr.params}
                for step in tr.steps:
                    if actions is not None and step.name not in actions:
                        self.report("E302", f"'{step.name}' is not an action of target '{target}'", step.span,
                                    expected="one of: " + ", ".join(sorted(actions)), found=step.name,
                                    suggestion=did_you_mean(step.name, actions))
                    elif actions is not None and len(actions[step.name].params) != len(step.args):
                        a = actions[step.name]
                        self.report("E303", f"action '{step.name}' of '{target}' takes {len(a.params)} argument(s), "
                                    f"{len(step.args)} given", step.span,
                                    expected=f"{a.name}({', '.join(a.params)})",
                                    found=f"{step.name}({', '.join(t.text() for t in step.args)})")
                    for term in step.args:
                        self.check_term(term, local, f"the translation of '{tr.subtask}'")

    def check_tasks(self) -> None:
        sc = self.scope
        achievable = {(lit.predicate, lit.positive) for s in sc.subtasks.values() for lit in s.post}
        for task in sc.tasks.values():
            self.check_params(task.params, f"task '{task.name}'")
            params = {p.name: p for p in task.params}
            if not task.say or not task.goal:
                missing = "instruction templates ('say')" if not task.say else "goal conditions ('goal')"
                self.report("E404", f"task '{task.name}' has no {missing}", task.span,
                            expected="say \"...\" and goal ... clauses", found=f"no {missing.split(' (')[0]}")
            for text, sp in zip(task.say, task.say_spans, strict=False):
                self.check_template(re.sub(r"\{(a|an|the) ", "{", text), params, sp, f"task '{task.name}'")
            for lit in task.goal:
                self.check_literal(lit, params, f"the goal of task '{task.name}'")
                if lit.predicate in sc.predicates and (lit.predicate, lit.positive) not in achievable:
                    sign = "" if lit.positive else "not "
                    self.report("E401", f"goal '{sign}{lit.predicate}' of task "
                               f"'{task.name}' is achieved by no subtask", lit.span,
                               expected=f"a subtask whose effects include {sign}{lit.predicate}(...)",
                               found="none", suggestion="add the effect to a subtask or drop the goal")
            for call in task.critical:
                sub = sc.subtasks.get(call.name)
                if sub is None:
                    self.report("E402", f"critical subtask '{call.name}' of task '{task.name}' is not in the domain",
                               call.span, expected="a declared subtask", found=call.name,
                               suggestion=did_you_mean(call.name, sc.subtasks))
                    continue
                if len(sub.params) != len(call.args):
                    self.report("E202", f"subtask '{sub.name}' takes {len(sub.params)} argument(s), "
                               f"{len(call.args)} given", call.span,
                               expected=f"{sub.name}({', '.join(p.name for p in sub.params)})",
                               found=f"{call.name}({', '.join(t.text() for t in call.args)})")
                    continue
                for term, sp in zip(call.args, sub.params, strict=False):
                    self.check_term(term, params, f"the critical subtasks of '{task.name}'", wildcard=True)
                    self.check_class_match(term, sp, params, call)

    def check_class_match(self, term: ast.Term, sp: ast.Param, params: dict[str, ast.Param], call: ast.Call) -> None:
        sc = self.scope
        if term.is_wildcard or sc.unloaded or not all(c in sc.metaclasses for c in sp.classes):
            return
        want = {m for c in sp.classes for m in sc.metaclasses[c]}
        if term.name in params:
            tp = params[term.name]
            if term.suffix or not all(c in sc.metaclasses for c in tp.classes):
                return
            have = {m for c in tp.classes for m in sc.metaclasses[c]}
            if not have & want:
                self.report("E204", f"'{term.name}' is {'|'.join(tp.classes)}, but '{call.name}' expects "
                            f"{'|'.join(sp.classes)} for '{sp.name}'", term.span,
                            expected='|'.join(sp.classes), found='|'.join(tp.classes))
        elif term.name in self.all_members() and term.name not in want:
            self.report("E204", f"'{term.name}' is not a member of {'|'.join(sp.classes)} "
                       f"('{call.name}' parameter '{sp.name}')", term.span,
                       expected=f"a member of {'|'.join(sp.classes)}", found=term.name)

    # ---- lowering ---------------------------------------------------------------------------
    def lower(self) -> ir.Domain:
        sc = self.scope

        def term(t: ast.Term, params: set[str]) -> ir.Term:
            if t.is_wildcard:
                return ir.Term(kind="any", value="_")
            return ir.Term(kind="param" if t.name in params else "const", value=t.name, suffix=t.suffix)

        def literal(lit: ast.Literal, params: set[str]) -> ir.Literal:
            return ir.Literal(predicate=lit.predicate, args=tuple(term(a, params) for a in lit.args),
                              positive=lit.positive, count=lit.count)

        def param(p: ast.Param) -> ir.Param:
            return ir.Param(name=p.name, classes=p.classes, default=p.default)

        subtasks = []
        for i, sub in enumerate(sc.subtasks.values()):
            names = {p.name for p in sub.params}
            subtasks.append(ir.Subtask(
                name=sub.name, label=node_label(i), params=tuple(param(p) for p in sub.params),
                template=sub.template, pre=tuple(literal(x, names) for x in sub.pre),
                post=tuple(literal(x, names) for x in sub.post)))
        overrides = tuple(ir.EdgeOverride(kind=r.kind, source=r.source, target=r.target, reason=r.reason)
                            for r in sc.rules)
        exclusive = tuple(ir.ExclusiveGroup(predicates=g.predicates, description=g.description)
                            for g in sc.exclusive)
        universe = Universe.build(sc.metaclasses, [g.predicates for g in exclusive])
        edges = build_edges(universe, subtasks, overrides)
        translations = {
            target: {name: ir.Translation(
                subtask=name, params=tr.params,
                steps=tuple(ir.Step(action=s.name, args=tuple(term(a, set(tr.params)) for a in s.args))
                            for s in tr.steps)) for name, tr in table.items()}
            for target, table in sc.translations.items()}
        tasks = []
        for task in sc.tasks.values():
            names = {p.name for p in task.params}
            tasks.append(ir.TaskType(
                name=task.name, description=task.description, params=tuple(param(p) for p in task.params),
                templates=task.say, goal=tuple(literal(x, names) for x in task.goal),
                critical=tuple(ir.CriticalStep(subtask=c.name, args=tuple(term(a, names) for a in c.args))
                               for c in task.critical)))
        sources = tuple(ir.SourceRef(path=path, sha256=hashlib.sha256(text.encode()).hexdigest())
                        for path, text in {**self.program.texts, **self.program.data_texts}.items())
        return ir.Domain(
            compiler_version=COMPILER_VERSION, name=sc.domain.name if sc.domain else "unnamed",
            description=sc.description, sources=sources,
            metaclasses=tuple(ir.MetaClass(name=n, description=sc.metaclass_decl[n].description
                                           if n in sc.metaclass_decl else "", members=tuple(m))
                              for n, m in sc.metaclasses.items()),
            predicates=tuple(ir.Predicate(name=p.name, params=p.params, gloss=p.gloss)
                             for p in sc.predicates.values()),
            init=tuple(literal(x, set()) for x in sc.init), exclusive=exclusive,
            subtasks=tuple(subtasks), edges=tuple(edges), overrides=overrides,
            targets=tuple(ir.Target(name=n, description=sc.target_desc.get(n, ""),
                                    actions=tuple(ir.TargetAction(name=a.name, params=a.params,
                                                                  description=a.description)
                                                  for a in acts.values()))
                            for n, acts in sc.targets.items()),
            translations=translations, tasks=tuple(tasks), start_subtasks=())

    def graph_warnings(self, domain: ir.Domain) -> None:
        sc = self.scope
        succ = domain.successors
        seen = set(domain.start_subtasks)
        queue = deque(seen)
        while queue:
            for nxt in succ[queue.popleft()]:
                if nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
        goal_preds = {(lit.predicate, lit.positive) for t in domain.tasks for lit in t.goal}
        finishing = {s.name for s in domain.subtasks
                     if not goal_preds or any((lit.predicate, lit.positive) in goal_preds for lit in s.post)}
        pred: dict[str, list[str]] = {s.name: [] for s in domain.subtasks}
        for e in domain.edges:
            pred[e.target].append(e.source)
        can_finish, queue = set(finishing), deque(finishing)
        while queue:
            for prev in pred[queue.popleft()]:
                if prev not in can_finish:
                    can_finish.add(prev)
                    queue.append(prev)
        for s in domain.subtasks:
            decl = sc.subtasks[s.name]
            if s.name not in seen:
                self.report("W701", f"subtask '{s.name}' is unreachable from any start", decl.span,
                            expected="a path from a subtask enabled by 'init'", found="no incoming path",
                            suggestion="check its preconditions, add an 'init' fact or an 'allow' line")
            if s.name not in can_finish:
                self.report("W702", f"subtask '{s.name}' cannot lead to completion of any task", decl.span,
                            expected="a path to a subtask that achieves a task goal", found="none")
        if not sc.init_declared and sc.domain is not None:
            n = len(domain.start_subtasks)
            self.report("W704", f"domain '{domain.name}' has no 'init': nothing is known to hold at the start, so "
                      f"{n} of {len(domain.subtasks)} subtasks are start nodes", sc.domain.span,
                      expected="an 'init' line with the facts that hold at the start", found="no 'init'",
                      suggestion="add e.g. 'init hand_empty', or 'init none' if each task's start state comes "
                                 "from the environment")
        for target in domain.translations:
            for s in domain.subtasks:
                if s.name not in domain.translations[target]:
                    self.report("W703", f"subtask '{s.name}' has no translation for target '{target}'",
                              sc.subtasks[s.name].span)


def ast_text(lit: ast.Literal) -> str:
    """`pred(a, b)` or `pred` (no polarity), as written."""
    return lit.predicate + (f"({', '.join(t.text() for t in lit.args)})" if lit.has_parens else "")


def node_label(i: int) -> str:
    """A, B, ..., Z, AA, AB, ...: the labels the task-graph prompt uses."""
    label = ""
    i += 1
    while i:
        i, r = divmod(i - 1, 26)
        label = chr(65 + r) + label
    return label


def analyze(program: Program) -> tuple[ir.Domain | None, list[Diagnostic]]:
    """Run every check; lower to the IR when there are no errors."""
    an = Analyzer(program)
    an.diags += program.diagnostics
    if program.unusable:
        return None, an.diags
    an.collect()
    an.check_subtasks()
    an.check_rules()
    an.check_translations()
    an.check_tasks()
    if any(d.is_error for d in an.diags):
        return None, an.diags
    domain = an.lower()
    domain = domain.model_copy(update={"start_subtasks": tuple(start_nodes(domain))})
    if not domain.start_subtasks:
        span = an.scope.domain.span if an.scope.domain else ast.Span(program.root, 1, 1)
        what = "declares no subtasks" if not domain.subtasks else "has no subtask whose preconditions 'init' allows"
        an.report("E405", f"domain '{domain.name}' {what}, so no plan can start", span,
                  expected="at least one subtask that can run first", found="none",
                  suggestion="add a subtask, or an 'init' fact its preconditions need")
        return None, an.diags
    an.graph_warnings(domain)
    return domain, an.diags
