"""The HTTP contract (schemas, errors, examples) and the operations behind it: JSON in,
library calls, JSON out."""
