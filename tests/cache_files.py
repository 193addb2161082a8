"""The files of a cache folder, told apart: the entries of utterances, and the packs."""


def pack_rows(folder):
    """The packs' row files below ``folder``."""
    return sorted(folder.rglob("*.rows.npy"))


def entry_files(folder):
    """The entry files below ``folder``, the packs' own entries left out."""
    packs = {p.name.split(".")[0] for p in pack_rows(folder)}
    return sorted(p for p in folder.rglob("*.entry") if p.name.split(".")[0] not in packs)
