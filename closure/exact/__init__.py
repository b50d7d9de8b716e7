"""Number types and exact predicates: vectors over any field, the float filter, double-doubles, surds."""
