"""AI2-THOR object metadata flags for ALFRED's classes (ai2thor.allenai.org, "Object Types"): which types the
novel interactions (break, fill, dirty, cook, use up) apply to. Shared by the world and the dataset filters."""

from __future__ import annotations

THOR_PROPERTIES: dict[str, frozenset[str]] = {
    "breakable": frozenset({"Bowl", "CellPhone", "Cup", "Egg", "Laptop", "Mug", "Plate", "Statue", "Vase",
                            "WineBottle"}),
    "canFillWithLiquid": frozenset({"Bowl", "Cup", "Kettle", "Mug", "Pot", "WateringCan", "WineBottle"}),
    "dirtyable": frozenset({"Bowl", "Cloth", "Cup", "Mug", "Pan", "Plate", "Pot"}),
    "cookable": frozenset({"BreadSliced", "Potato", "PotatoSliced"}),
    "canBeUsedUp": frozenset({"DishSponge", "SoapBar", "SoapBottle", "TissueBox", "ToiletPaper"}),
}
WATER_SOURCES = ("SinkBasin", "BathtubBasin", "Faucet", "CoffeeMachine")  # where FillObjectWithLiquid works
HEAT_SOURCES = ("StoveBurner", "Microwave")  # where CookObject works
