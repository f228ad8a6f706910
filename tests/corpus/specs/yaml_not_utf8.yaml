# defect: invalid UTF-8
name: ÿþý
