/** A {@link Viewer} living in a div for as long as the component that owns it. */
import { useEffect, useRef, useState } from "react";
import { Viewer } from "../scene/viewer";

export function useViewer(): [React.RefObject<HTMLDivElement | null>, Viewer | null] {
  const ref = useRef<HTMLDivElement | null>(null);
  const [viewer, setViewer] = useState<Viewer | null>(null);
  useEffect(() => {
    if (ref.current === null) return;
    const made = new Viewer(ref.current);
    setViewer(made);
    return () => {
      made.dispose();
      setViewer(null);
    };
  }, []);
  return [ref, viewer];
}
