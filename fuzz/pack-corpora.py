#!/usr/bin/env python3
"""Packs each fuzz target's corpus directory, fuzz/corpus/<target>/, into the one archive that is
committed, fuzz/corpus/<target>_seed_corpus.zip (the OSS-Fuzz seed-corpus convention), and with
--unpack does the reverse (what `cargo fuzz run` and `cargo fuzz cmin` need: a directory).

    python3 fuzz/pack-corpora.py            # pack every fuzz/corpus/<target>/ (after cmin)
    python3 fuzz/pack-corpora.py --unpack   # unpack every archive into fuzz/corpus/<target>/

Packing is deterministic (entries sorted by name, fixed timestamps, deflate level 9), so packing
the same files twice gives the same bytes. The unpacked directories are not tracked (.gitignore).
tests/tests/fuzz_regressions.rs replays every entry of every archive.
"""
import pathlib
import sys
import zipfile

CORPUS = pathlib.Path(__file__).resolve().parent / "corpus"
SUFFIX = "_seed_corpus.zip"


def pack():
    for target in sorted(p for p in CORPUS.iterdir() if p.is_dir()):
        files = sorted(f for f in target.iterdir() if f.is_file())
        archive = CORPUS / f"{target.name}{SUFFIX}"
        with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as z:
            for f in files:
                info = zipfile.ZipInfo(f.name, date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                z.writestr(info, f.read_bytes(), compresslevel=9)
        print(f"{archive.name}: {len(files)} inputs")


def unpack():
    for archive in sorted(CORPUS.glob(f"*{SUFFIX}")):
        target = CORPUS / archive.name[: -len(SUFFIX)]
        target.mkdir(exist_ok=True)
        with zipfile.ZipFile(archive) as z:
            for name in z.namelist():
                if "/" in name or name in ("", ".", ".."):
                    sys.exit(f"{archive}: entry {name!r} is not a plain file name")
                (target / name).write_bytes(z.read(name))
            print(f"{target.name}/: {len(z.namelist())} inputs")


if __name__ == "__main__":
    if sys.argv[1:] == ["--unpack"]:
        unpack()
    elif sys.argv[1:] == []:
        pack()
    else:
        sys.exit(__doc__)
