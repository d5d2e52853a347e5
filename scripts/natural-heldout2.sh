# Sourced by scripts/omp-dictionary-size.sh and scripts/aggregation-window.sh: the eight natural
# images split 6 (K-SVD training, $W/train6) / 2 (rocket and gravel, $W/heldout2), and the held-out
# pair's dataset specs at Psi = 8 under thesis-table2 ($W/heldout2-psi8-table2.json) and at Psi 6, 8 in
# value space ($W/heldout2-values.json). Never Kodak.
# Needs W (work folder) and PB (phasebench binary) set; defines train_dictionary TRAINED KEPT.
mkdir -p "$W/train6" "$W/heldout2"
for f in ../shared/data/natural/*; do
  case "$(basename "$f")" in
    rocket.*|gravel.*) cp -f "$f" "$W/heldout2/" ;;
    *.png|*.jpg) cp -f "$f" "$W/train6/" ;;
  esac
done
cat > "$W/heldout2-psi8-table2.json" <<JSON
{"kind": "uniform", "name": "natural-heldout2-psi8-table2", "camera": "thesis-table2", "sources": ["$W/heldout2"], "psi": [8], "train_fraction": 0, "seed": 11}
JSON
# The pair at Psi 6 and 8 through thesis-kowa in value space (the Table-2 condition): $W/heldout2-values.json.
cat > "$W/heldout2-values.json" <<JSON
{"kind": "uniform", "name": "natural-heldout2-values", "camera": "thesis-kowa", "sources": ["$W/heldout2"], "psi": [6, 8], "train_fraction": 0, "seed": 11, "photo_encoding": "values"}
JSON
# K-SVD on the six training images: TRAINED atoms learnt, KEPT kept, in $W/dict-TRAINED-KEPT.
train_dictionary() {
  local d="$W/dict-$1-$2"
  [ -f "$d/dictionary.json" ] || "$PB" --seed 1 --log-level warn sparse train --out "$d" --images "$W/train6" --samples 100000 \
    --trained-atoms "$1" --atoms "$2" --iterations 20 --sparsity 6
}
