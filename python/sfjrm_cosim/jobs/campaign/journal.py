"""What a long run has finished, kept on disk so that an interrupted run (Ctrl-C, the client killed)
resumes where it stopped: every finished row is appended to a JSON-lines file named by a digest of
everything that decides the rows (the sets, the configurations, the stop time, the FMUs' bytes);
started again with the same arguments, the run skips the rows the file holds and computes only the
others. The job removes the file once the run's own files are written (`driver.forget`).

Floats are written as Python's ``repr`` (``json``), so a row read back is the row that was written,
bit for bit (inf and nan included).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path


def digest(*parts) -> str:
    """A digest of JSON-able parts and bytes."""
    h = hashlib.sha256()
    for part in parts:
        h.update(part if isinstance(part, bytes) else json.dumps(part, sort_keys=True, default=str).encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


class Journal:
    """The rows finished so far under ``folder/<key>.jsonl``, by task key (a JSON-able tuple)."""

    def __init__(self, folder: Path, key: str):
        self.path = Path(folder) / f"{key}.jsonl"
        self.done: dict[str, dict] = {}
        if self.path.is_file():
            for line in self.path.read_text().splitlines():
                try:
                    entry = json.loads(line)
                except json.JSONDecodeError:  # the last line of a run killed while writing it
                    continue
                self.done[entry["task"]] = entry["row"]
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = self.path.open("a")

    @staticmethod
    def task(key) -> str:
        return json.dumps(key)

    def record(self, key, row: dict):
        """Keep a finished row (written through at once)."""
        task = self.task(key)
        self.done[task] = row
        self._file.write(json.dumps({"task": task, "row": row}) + "\n")
        self._file.flush()

    def close(self):
        """Close the file (it stays for the next run until the job forgets it)."""
        self._file.close()
