elements:
  u:
    <<: 5
