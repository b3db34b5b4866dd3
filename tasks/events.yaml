# python -m lfo.events path=DIR_OR_FILE out=FILE: slot labels of every labelled window (JSON list).
path: null               # an ecat_learning XML file or a folder of them; relative to your cwd
out: null                # output JSON file (written atomically); null = print to stdout
artifacts: artifacts/events   # the trained model is read from <artifacts>/model
decoder: null            # null = the model's own (crf | independent)
