"""Natural-language rendering of task templates: `{a o}` -> "a butter knife", `{the r}` -> "the counter top"."""

from __future__ import annotations

import re

_CAMEL = re.compile(r"(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])")
_PLACEHOLDER = re.compile(r"\{(?:(a|an|the) )?(\w+)\}(s?)")
_ARTICLE = re.compile(r"\b(an?|An?) (\w+)")
_SPECIAL = {"Glassbottle": "glass bottle", "TVStand": "TV stand", "CD": "CD", "BasketBall": "basketball",
            "GarbageCan": "garbage can", "KeyChain": "key chain", "CellPhone": "cell phone"}
_SUFFIX_WORDS = {"Sliced": "slice"}
_IRREGULAR = {"knife": "knives", "shelf": "shelves", "potato": "potatoes", "tomato": "tomatoes"}


def words(name: str) -> str:
    """`ButterKnife` -> "butter knife"; `AppleSliced` -> "apple slice"; `CD` -> "CD"."""
    if name in _SPECIAL:
        return _SPECIAL[name]
    for suffix, word in _SUFFIX_WORDS.items():
        if name.endswith(suffix) and len(name) > len(suffix):
            return f"{words(name[: -len(suffix)])} {word}"
    return " ".join(w if w.isupper() and len(w) > 1 else w.lower() for w in _CAMEL.split(name))


def article(phrase: str) -> str:
    return ("an " if phrase[:1].lower() in "aeiou" and not phrase.isupper() else "a ") + phrase


def plural(phrase: str) -> str:
    head, _, last = phrase.rpartition(" ")
    if last in _IRREGULAR:
        out = _IRREGULAR[last]
    elif last.endswith(("s", "x", "ch", "sh")):
        out = last + "es"
    elif last.endswith("y") and last[-2:-1] not in "aeiou":
        out = last[:-1] + "ies"
    else:
        out = last + "s"
    return f"{head} {out}" if head else out


def render(template: str, values: dict[str, str]) -> str:
    """Fill `{x}`, `{a x}`, `{the x}` and plural `{x}s` with the words of the bound object types."""

    def fill(m: re.Match) -> str:
        det, name, s = m.group(1), m.group(2), m.group(3)
        phrase = words(values[name])
        if s:
            phrase = plural(phrase)
        if det in ("a", "an"):
            return article(phrase)
        return f"the {phrase}" if det == "the" else phrase

    text = _ARTICLE.sub(lambda m: _fix_article(m.group(1), m.group(2)), _PLACEHOLDER.sub(fill, template))
    return text[:1].upper() + text[1:]


def _fix_article(det: str, word: str) -> str:
    an = word[:1].lower() in "aeiou" and not word.isupper()
    new = ("an" if an else "a") if det.lower() in ("a", "an") else det
    return (new.capitalize() if det[:1].isupper() else new) + " " + word
