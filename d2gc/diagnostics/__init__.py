"""Diagnostics, the first stage every other one reports through: the record (:mod:`.record`),
the registry of codes with their documentation (:mod:`.codes`), and the renderers to text,
JSON, SARIF and GitHub annotations (:mod:`.render`)."""

from d2gc.diagnostics.record import (
    Diagnostic, DiagnosticError, Location, Severity, has_errors, headline, make, sorted_diagnostics,
)

__all__ = ["Diagnostic", "DiagnosticError", "Location", "Severity", "has_errors", "headline", "make",
           "sorted_diagnostics"]
