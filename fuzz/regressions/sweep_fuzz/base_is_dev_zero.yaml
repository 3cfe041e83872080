base: /dev/zero
