//! Qualitative Spatial Relations: one calculus per file, conceptual neighbourhoods, and the QSR state of a unit (`Perspective`).
