"""The deck kinds: the one registry that the launcher, the deck's Python side and the
readers look a deck up in.

A kind names its deck file, its parameter type, its result file and result type, the
module that analyses its run folders and the function that names a point's run folder.
"""

import importlib
from dataclasses import dataclass
from pathlib import Path

from .fluid_params import FluidParams
from .params import KappaParams
from .plugin import REPO_ROOT


@dataclass(frozen=True)
class DeckKind:
    """One deck of the repository.

    name: the kind ("kappa", "fluid": meta.json's 'deck', lucy-kappa run --deck); params:
    its parameter type (whose DECK is the deck file); result_file:
    the file its final analysis writes into the run folder; result_type_name: that file's
    type in results; analysis_name: the module whose analyse_folder and summary_line read
    its run folders; folder_name: the function of sweeps that names a point's run folder
    (root, the point's values).
    """

    name: str
    params: type
    result_file: str
    result_type_name: str
    analysis_name: str
    folder_name: str

    @property
    def deck(self):
        """The deck file relative to the repository, as its parameter type names it (DECK)."""
        return self.params.DECK.relative_to(REPO_ROOT).as_posix()

    def deck_path(self, repo):
        """The deck file in the repository (or deck snapshot) at repo."""
        return Path(repo) / self.deck

    @property
    def result_type(self):
        """The result type (results.KappaResult, results.TransportResult)."""
        return getattr(importlib.import_module(f"{__package__}.results"), self.result_type_name)

    def read_result(self, folder):
        """The result file of a run folder of this kind, as its result type."""
        return self.result_type.read(Path(folder) / self.result_file)

    @property
    def analysis(self):
        """The module that analyses a run folder of this kind (its analyse_folder)."""
        return importlib.import_module(f"{__package__}.{self.analysis_name}")

    @property
    def folder(self):
        """folder(root, values): the run folder of a point of this kind in root."""
        return getattr(importlib.import_module(f"{__package__}.sweeps"), self.folder_name)


KINDS = {kind.name: kind for kind in (
    DeckKind("kappa", KappaParams, "kappa.json", "KappaResult", "kappa",
             "point_folder"),
    DeckKind("fluid", FluidParams, "transport.json", "TransportResult",
             "fluid", "fluid_folder"),
)}


def deck_kind(name):
    """The DeckKind of name; ValueError naming the kinds there are for another name."""
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError(f"no deck kind {name!r} (the kinds are {', '.join(KINDS)})") from None
