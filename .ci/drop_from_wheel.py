"""Remove one file from a wheel, in place (the experiment of wheel_roundtrip.sh: a package-data
file missing from the wheel must fail the round trip).  Usage: drop_from_wheel.py WHEEL MEMBER"""
import shutil
import sys
import zipfile
from pathlib import Path


def drop(wheel: Path, member: str) -> None:
    kept = wheel.with_suffix(".tmp")
    with zipfile.ZipFile(wheel) as source, zipfile.ZipFile(kept, "w", zipfile.ZIP_DEFLATED) as target:
        if member not in source.namelist():
            sys.exit(f"drop_from_wheel: {member} is not in {wheel.name}")
        for info in source.infolist():
            if info.filename != member:
                target.writestr(info, source.read(info))
    shutil.move(kept, wheel)
    print(f"removed {member} from {wheel.name}")


if __name__ == "__main__":
    drop(Path(sys.argv[1]), sys.argv[2])
