"""Instruction rendering: articles, CamelCase words, slices, plurals."""

from graphthink.datasets.text import plural, render, words


def test_words_and_articles():
    assert words("ButterKnife") == "butter knife" and words("CounterTop") == "counter top"
    assert words("AppleSliced") == "apple slice" and words("TVStand") == "TV stand" and words("CD") == "CD"
    assert render("Put {a o} in {the r}.", {"o": "ButterKnife", "r": "CounterTop"}) == \
        "Put a butter knife in the counter top."
    assert render("heat {a o}.", {"o": "AppleSliced"}) == "Heat an apple slice."
    assert render("Slice {a a} and wash a {a} slice.", {"a": "Egg"}) == "Slice an egg and wash an egg slice."


def test_plurals():
    assert render("Put two {o}s in {the r}.", {"o": "Knife", "r": "Box"}) == "Put two knives in the box."
    assert plural("glass bottle") == "glass bottles" and plural("potato") == "potatoes" and plural("box") == "boxes"
