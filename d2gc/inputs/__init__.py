"""What d2gc reads, checked: the tables of the 122 design parameters and the 26 body
measurements, safe loading of YAML and JSON with source positions, the design and body
readers (and the body completion), the design rules, the JSON Schemas and the Hypothesis
strategies over the whole space."""
