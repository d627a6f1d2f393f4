%YAML:1.d:
 n:}

d:
-p