"""Capture of the messages FMUs send through the FMI 2.0 logger callback.

The logger is variadic in C (``logger(env, instance, status, category, message, ...)``) and ctypes
cannot read the varargs. fmpy ships a native proxy (fmpy.logging.addLoggerProxy) that formats the
message with vsnprintf and forwards the result to the Python callback, so a message sent as "%s" plus
an argument and a plain message both arrive here as the final text.

The proxy keeps ONE global pointer to the Python callback: the last one registered wins, for every
callbacks struct proxied before. Hence a single process-wide sink (``sink()``), whose ctypes objects
stay alive until the process ends; records carry the instance name to tell instances apart.
"""

from ctypes import byref
from dataclasses import dataclass

from fmpy import calloc, free
from fmpy.fmi2 import (
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")


@dataclass(frozen=True)
class LogRecord:
    instance: str
    status: int
    category: str
    message: str

    def __str__(self):
        label = STATUS[self.status] if 0 <= self.status < len(STATUS) else str(self.status)
        return f"[{self.instance}|{label}|{self.category}] {self.message}"


def _text(raw):
    return raw.decode("utf-8", errors="replace") if raw is not None else ""


class LogSink:
    def __init__(self):
        self.records: list[LogRecord] = []
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self._allocate = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._free = fmi2CallbackFreeMemoryTYPE(free)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = self._allocate
        self.callbacks.freeMemory = self._free
        addLoggerProxy(byref(self.callbacks))

    def _log(self, _env, instance, status, category, message):
        self.records.append(LogRecord(_text(instance), int(status), _text(category), _text(message)))

    def of(self, instance, status=None):
        """Records of one instance, optionally only those with the given status."""
        return [r for r in self.records if r.instance == instance and (status is None or r.status == status)]


_SINK = None


def sink():
    global _SINK
    if _SINK is None:
        _SINK = LogSink()
    return _SINK
