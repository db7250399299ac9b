objects: [mug]
report_budgets: [0.1, banana]
