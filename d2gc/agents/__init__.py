"""Design agents: text, images and edit instructions become design files, checked by the compiler.

A language model never writes code here: it answers multiple-choice questions about the
garment, one per design parameter, with descriptive labels (``knee``, ``three-quarter``) that
the vocabulary (:mod:`d2gc.agents.vocabulary`) maps to values inside d2gc's ranges. The
answers are checked against a strict schema, re-asked when missing or invalid, and the design
they make is compiled; the compiler's diagnostics go back to the model, and d2gc's own verified
suggestions finish the repair.

* :mod:`d2gc.agents.backends` -- the models (scripted, lookup, OpenAI-compatible HTTP, local,
  projector) behind one protocol (:mod:`d2gc.agents.backends.base`);
* :mod:`d2gc.agents.vocabulary` -- each parameter's question and labels on a body (the label
  column of the parameter table is :mod:`d2gc.inputs.labels`), and which parameters a garment reads;
* :mod:`d2gc.agents.questions` -- the questionnaire, the strict answer schema, the label -> value map;
* :mod:`d2gc.agents.flow` -- the question flow (switches first, then what the garment reads);
* :mod:`d2gc.agents.repair_loop` -- compile, diagnostics back to the model, verified repairs;
* :mod:`d2gc.agents.designer` -- the whole session, brief to design file (``d2gc design``);
* :mod:`d2gc.agents.edit` -- edit instructions that change only the parameters they name;
* :mod:`d2gc.agents.transcript` -- every model exchange, saved for audit.

docs/agents.md describes the flow, the backends and the benchmark.
"""
