"""Event-driven replanning (paper 3.3): on an escalated low-level error or a completed subtask, decide KEEP or
REVISE, constrained by the task graph, with a bounded number of revisions; every decision is logged.

Decision procedure (the `source` of each logged decision says which part made the call):
1. the budget: after `max_replans` revisions the plan is kept (subtask completion) or the run gives up
   (error) — source "budget";
2. the backend (LLM or script), when there is one: a REVISE whose plan passes the planner's verifier from the
   current state is taken — source "llm"/"scripted". A KEEP is taken at a subtask checkpoint unless the rules
   find concrete evidence against the plan in the scene graph; after an error, KEEP would repeat the failure,
   so the rules decide;
3. the rules (graphthink.replanning.rules), task graph + scene graph — source "rule".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

from graphthink.memory.memory import SceneGraphMemory
from graphthink.plan import Step
from graphthink.replanning.backends import ReplanGenerator, revision_grammar
from graphthink.replanning.check import check_revision
from graphthink.replanning.decision import LOW_LEVEL_ERROR, Decision, Trigger, parse_verdict
from graphthink.replanning.prompt import replan_prompt
from graphthink.replanning.rules import RuleContext, RuleState, repair
from gtdomain.ir import Domain

MAX_REPLANS = 6


class Replanner:
    def __init__(self, domain: Domain, backend: ReplanGenerator | None = None, max_replans: int = MAX_REPLANS) -> None:
        self.domain = domain
        self.backend = backend
        self.max_replans = max_replans
        self.revisions = 0
        self.log: list[Decision] = []
        self.rules = RuleState()

    def reset(self) -> None:
        self.revisions = 0
        self.log = []
        self.rules = RuleState()

    def decide(self, trigger: Trigger, instruction: str, original: Sequence[Step], plan: Sequence[Step],
               memory: SceneGraphMemory, env_objects: Mapping[str, Sequence[str]]) -> Decision:
        plan = tuple(plan)
        prompt = replan_prompt(self.domain, instruction, original, plan, trigger, memory.lines())
        decision = replace(self._decide(trigger, prompt, plan, memory, env_objects), prompt=prompt)
        if decision.verdict == "revise":
            self.revisions += 1
        self.log.append(decision)
        return decision

    def _decide(self, trigger: Trigger, prompt: str, plan: tuple[Step, ...], memory: SceneGraphMemory,
                env_objects: Mapping[str, Sequence[str]]) -> Decision:
        rest = plan[trigger.resume:]
        error = trigger.kind == LOW_LEVEL_ERROR
        if self.revisions >= self.max_replans:
            verdict = "give_up" if error else "keep"
            return Decision(verdict, "budget", rest, f"replan budget spent ({self.max_replans} revisions)", trigger)
        rejected: list[str] = []
        raw = ""
        llm_keep = False
        if self.backend is not None:
            last = plan[trigger.resume - 1].action if trigger.resume else None
            grammar = revision_grammar(self.domain, env_objects, last) if self.backend.constrained else None
            raw = self.backend.generate(prompt, grammar)
            parsed = parse_verdict(raw)
            if parsed.verdict == "revise" and parsed.steps:
                problems = check_revision(self.domain, env_objects, plan[:trigger.resume], parsed.steps)
                if not problems:
                    return Decision("revise", self.backend.name, parsed.steps, "the model's revision verifies",
                                    trigger, raw)
                rejected.append(f"{self.backend.name}: REVISE plan fails verification: {problems[0]}")
            elif parsed.verdict == "keep" and not error:
                llm_keep = True
            elif parsed.verdict == "keep":
                rejected.append(f"{self.backend.name}: KEEP after an error would repeat the failure")
            else:
                rejected.append(f"{self.backend.name}: {parsed.error}")
        fix = repair(RuleContext(self.domain, memory, env_objects, plan, trigger, self.rules))
        if llm_keep and fix.verdict != "revise":
            return Decision("keep", self.backend.name, rest, "the model keeps the plan", trigger, raw)
        if llm_keep:
            rejected.append(f"{self.backend.name}: KEEP overridden by scene-graph evidence")
        return Decision(fix.verdict, "rule", fix.plan, fix.reason, trigger, raw, tuple(rejected))
