# expect: 3:1: error: engin: unknown key
schema_version: 1
engin:
  name: x
