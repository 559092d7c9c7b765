<!-- Bad input: plain text, not XML -->
robot waco
  link base_link
