# expect: 2:1: error: expected a map of keys
ÿþ garbage
