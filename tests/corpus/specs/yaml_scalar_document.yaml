# defect: the document is a number
42
