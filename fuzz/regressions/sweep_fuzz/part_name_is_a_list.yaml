parts:
  - name: [x]
