"""The GPSR command generator's command line (the generator is virbot_vr/trial/commands.py).

    python benchmarks/gpsr_generator.py ARENA_FOLDER [--seed N] [--count N] [--out FILE]
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: the repository root holds virbot_vr
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from virbot_vr.trial.commands import (  # noqa: E402,F401  (the names the benchmarks and tests use)
    FIXED_ATOMS,
    KINDS,
    Item,
    arena_atoms,
    atoms_of,
    format_items,
    generate,
    main,
    write_items,
)

if __name__ == "__main__":
    sys.exit(main())
