# Table of contents: generated from course.toml (python -m autograder.course toc); do not edit.
format: jb-book
root: index
parts:
  - caption: Orientation
    chapters:
      - file: 00-the-lie
  - caption: Instruments
    chapters:
      - file: 01-error-metrics
      - file: 02-nees
      - file: 03-nis
      - file: 04-crlb
      - file: 05-monte-carlo
      - file: 06-ate-rpe
      - file: 07-trial-statistics
  - caption: Lab
    chapters:
      - file: 08-lab
  - caption: Practice
    chapters:
      - file: 09-interview-drills
      - file: 10-where-next
      - file: check-your-filter
  - caption: Reference
    chapters:
      - file: glossary
      - file: api
      - file: bibliography
      - file: cheat-sheet
