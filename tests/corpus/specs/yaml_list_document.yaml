# defect: the document is a list, not a mapping
- a
- b
