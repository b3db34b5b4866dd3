import pytest

from lfo.core.actions import ACTIONS, parse_action, parse_sentence, sentence_for
from lfo.utils.errors import InputError

NAMES = ["Shell", "Stella Artois"]


@pytest.mark.parametrize("text, expected", [
    ("Slide Shell away from Stella Artois ", ("away", 0, 1)),
    ("Slide Stella Artois toward Shell", ("closer", 1, 0)),
    ("Slide Shell closer to Stella Artois", ("closer", 0, 1)),
    ("slide shell next to stella artois", ("next_to", 0, 1)),
    ("Slide Stella Artois past Shell  ", ("past", 1, 0)),
    ("Slide Shell around Stella Artois", ("around", 0, 1)),
])
def test_sentences(text, expected):
    assert parse_sentence(text, NAMES) == expected


def test_aliases_and_errors():
    assert parse_action("toward") == "closer" and parse_action("next") == "next_to"
    assert [parse_action(a) for a in ACTIONS] == list(ACTIONS)
    with pytest.raises(InputError, match="expected one of closer"):
        parse_action("jump")
    with pytest.raises(InputError, match="no known action"):
        parse_sentence("Lift Shell over Stella Artois", NAMES)
    with pytest.raises(InputError, match="subject"):
        parse_sentence("Slide Shell past the cup", NAMES)
    assert sentence_for("next", "A", "B") == "Slide A next to B"
