# expect: error: the file is empty
