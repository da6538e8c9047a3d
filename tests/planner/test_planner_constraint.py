"""State-aware decoding constraint: the step oracle and the per-row token filter (no model needed)."""

from __future__ import annotations

from graphthink.planner.constraint import StateAwareSteps, StepFilter

ENV = {"obj": ["Apple", "Knife", "Tomato", "TomatoSliced"], "rec": ["CounterTop", "Fridge", "Microwave"],
       "mov": ["Bowl"], "spec": ["Fridge", "Microwave"]}
OPEN = '<think></think><answer>{"high_level": ["'


def test_first_steps_are_start_subtasks_whose_preconditions_hold(alfred_domain):
    steps = StateAwareSteps(alfred_domain, ENV)
    first = steps(())
    assert "PickupObject(Apple)" in first and "PickupObject(Bowl)" in first
    # nothing is held yet: no Put, Heat or Slice can come first
    assert not any(s.startswith(("PutObject", "HeatObject", "SliceObject")) for s in first)


def test_after_a_pickup_only_what_the_held_object_allows(alfred_domain):
    steps = StateAwareSteps(alfred_domain, ENV)
    nxt = steps(("PickupObject(Apple)",))
    assert "PutObject(Apple, CounterTop)" in nxt and "HeatObject(Apple, Microwave)" in nxt
    assert "HeatObject(Apple)" in nxt  # the default argument may be left out
    assert "PutObject(Knife, CounterTop)" not in nxt and "PickupObject(Knife)" not in nxt
    assert "SliceObject(Tomato)" not in nxt  # slicing needs the knife in hand
    assert "SliceObject(Tomato)" in steps(("PickupObject(Knife)",))


def test_an_invalid_prefix_admits_nothing(alfred_domain):
    assert StateAwareSteps(alfred_domain, ENV)(("PutObject(Apple, CounterTop)",)) == frozenset()


def test_filter_keeps_tokens_inside_allowed_steps(alfred_domain):
    flt = StepFilter(StateAwareSteps(alfred_domain, ENV))
    flt.accept(OPEN)
    assert flt.admits("Pick") and flt.admits("PickupObject(App")
    assert not flt.admits("Put") and not flt.admits("Heat")
    flt.accept("PickupObject(Apple")
    assert flt.admits(')",') and flt.admits(')"]')
    flt.accept(')", "')
    assert flt.steps == ("PickupObject(Apple)",)
    assert flt.admits("Put") and flt.admits("PutObject(Apple, Fri")
    assert not flt.admits("PutObject(Knife") and not flt.admits("PickupObject")


def test_filter_rejects_a_closing_quote_on_an_unfinished_step(alfred_domain):
    flt = StepFilter(StateAwareSteps(alfred_domain, ENV))
    flt.accept(OPEN + "PickupObject(App")
    assert not flt.admits('"')
    assert flt.admits('le)"')


def test_a_block_of_steps_repeats_at_most_three_times_in_a_row(alfred_domain):
    from graphthink.planner.constraint import MAX_REPEATS, looping_steps

    cycle = ("PickupObject(Apple)", "PutObject(Apple, CounterTop)")
    steps = StateAwareSteps(alfred_domain, ENV)
    assert "PickupObject(Apple)" in steps(cycle * 2)  # two apples placed one after another: allowed
    third = cycle * MAX_REPEATS + cycle[:1]
    assert "PutObject(Apple, CounterTop)" not in steps(third)  # the fourth copy of the block is refused
    assert steps(third) - {"PutObject(Apple, CounterTop)"}  # other ways on stay open
    assert looping_steps(("a",) * 3) == {"a"} and looping_steps(("a",) * 2) == set()
    assert looping_steps(("x", "a", "b", "a", "b", "a")) == set()


def test_a_step_occurs_at_most_four_times_in_a_plan():
    from graphthink.planner.constraint import MAX_OCCURRENCES, looping_steps

    varied = ("PickUp(cup)", "Put(cup, sink)", "PickUp(cup)", "Put(cup, cupboard)", "PickUp(cup)", "Put(cup, table)")
    assert looping_steps(varied) == set()  # each block differs, so the run-length guard alone lets it go on
    assert looping_steps((*varied, "PickUp(cup)", "Put(cup, desk)")) == {"PickUp(cup)"} and MAX_OCCURRENCES == 4
