# apps: ba_solve, ba_compare, bal_tool (issue 5)
